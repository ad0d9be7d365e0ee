"""TWC: temporal wavelet compression of animated meshes.

numpy, without VTK objects (twc.numpy_api):

    import numpy as np, twc
    data = twc.compress(positions, triangles, rate=2)   # (T, V, 3), (F, 3) -> bytes
    out = twc.decompress(data)                           # out.positions, out.cells, ...
    twc.info(data)                                       # as `twc info --json`

VTK algorithms, when VTK's own modules (vtkmodules) are importable (Debian's
/usr/bin/python3 with python3-paraview, or pvpython). VTK 9.2's wrapped classes
take no keyword arguments: set the properties with their setters.

    import twc
    reader = twc.vtkTWCReader()
    reader.SetFileName("x.twc")
    reader.Update()

Classes: vtkTWCReader, vtkTWCWriter (module twc.TWCIO) and vtkTemporalWaveletFilter,
vtkTemporalWaveletQuantizer, vtkTemporalErrorFilter (module twc.TWCFilters).
"""
# The numpy API needs only numpy: a Python without VTK still has it.
from .numpy_api import Decoded, Error, compress, decompress, info  # noqa: F401

try:
    # The wrapped classes derive from VTK's: load those first so that their
    # Python types exist when ours are registered.
    import vtkmodules.vtkCommonExecutionModel  # noqa: F401
    import vtkmodules.vtkIOCore  # noqa: F401
except ImportError:
    pass  # no VTK in this Python: the numpy API only
else:
    from .TWCFilters import *  # noqa: F401,F403
    from .TWCIO import *  # noqa: F401,F403
