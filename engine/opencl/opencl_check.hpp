// cl_int status codes to strand::Error. Every OpenCL call of the backend goes
// through check(): a failure throws Error(DeviceFailure, "opencl: <call>",
// "<SYMBOLIC_NAME> (<code>) <detail>").
#pragma once

#include <CL/cl.h>

#include <string>

namespace strand::opencl {

// "CL_OUT_OF_RESOURCES" for -5; "unknown OpenCL error" for codes not known.
const char* errorName(cl_int code) noexcept;
// "CL_OUT_OF_RESOURCES (-5)".
std::string describeError(cl_int code);
// Throws Error(ErrorCode::DeviceFailure, "opencl: " + call, describeError(code)
// + " " + detail) unless code is CL_SUCCESS.
void check(cl_int code, const char* call, const std::string& detail = {});

}  // namespace strand::opencl
