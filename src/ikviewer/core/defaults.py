"""Defaults shared by the readers, writers, the command line and the viewer (this module
imports nothing, so the command line can read it without loading numpy)."""

#: frames per second of a motion whose file stores none (AMC; a BVH with Frame Time 0):
#: CMU and HDM05 capture at 120
DEFAULT_FRAME_RATE = 120.0
