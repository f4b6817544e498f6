"""Strand from Python: thin-structure segmentation (Frangi, directional blur),
optical flow, stereo geometry and frame pipelines on cpu, Vulkan and OpenCL.

NumPy arrays go in without a copy where their layout allows and come back
owning the engine's images (docs/embedding.md, "Python").
"""

from ._strand import (
    __version__,
    # errors
    Error, ErrorCode, InvalidArgument, InvalidImage, BackendUnavailable, DeviceFailure,
    CompileFailure, IoError, InternalError,
    # devices
    Device, DeviceInfo, devices,
    # stage parameters
    FrangiParams, BlurParams, FlowParams,
    # one-call functions
    frangi, directional_blur, optical_flow,
    # stereo geometry
    Camera, StereoRig, read_rig, write_rig, read_camera, write_camera,
    # pipelines
    Pipeline,
)

__all__ = [name for name in dir() if not name.startswith("_")] + ["__version__"]
