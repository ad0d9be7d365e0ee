"""TWC: temporal wavelet compression of animated meshes, as VTK algorithms.

    import twc
    reader = twc.vtkTWCReader(FileName="x.twc")

Classes: vtkTWCReader, vtkTWCWriter (module twc.TWCIO) and vtkTemporalWaveletFilter,
vtkTemporalWaveletQuantizer, vtkTemporalErrorFilter (module twc.TWCFilters).
VTK's own modules (vtkmodules) must be importable: Debian's /usr/bin/python3 or
pvpython.
"""
# The wrapped classes derive from VTK's: load those first so that their Python
# types exist when ours are registered.
import vtkmodules.vtkCommonExecutionModel  # noqa: F401
import vtkmodules.vtkIOCore  # noqa: F401

from .TWCFilters import *  # noqa: F401,F403
from .TWCIO import *  # noqa: F401,F403
