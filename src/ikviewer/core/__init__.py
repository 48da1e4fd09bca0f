"""The pure core: parsing, skeleton, FK, IK, camera maths and picking (numpy + numba only)."""
