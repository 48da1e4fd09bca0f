"""ikviewer: interactive Jacobian inverse kinematics on Acclaim ASF/AMC skeletons."""

from .errors import AmcError, AsfError, IkViewerError, InputError, ParseError

__version__ = "0.1.0"

__all__ = ["AmcError", "AsfError", "IkViewerError", "InputError", "ParseError", "__version__"]
