#include <cstring>

#include "strand/backend.hpp"
#include "strand/error.hpp"

namespace strand {

const char* toString(BackendKind kind) {
  switch (kind) {
    case BackendKind::Cpu:
      return "cpu";
    case BackendKind::Vulkan:
      return "vulkan";
    case BackendKind::OpenCL:
      return "opencl";
  }
  return "?";
}

const char* toString(DeviceType type) {
  switch (type) {
    case DeviceType::DiscreteGpu:
      return "discrete-gpu";
    case DeviceType::IntegratedGpu:
      return "integrated-gpu";
    case DeviceType::VirtualGpu:
      return "virtual-gpu";
    case DeviceType::Cpu:
      return "cpu";
    case DeviceType::Other:
      return "other";
  }
  return "?";
}

BackendKind parseBackendKind(const std::string& name) {
  if (name == "cpu") return BackendKind::Cpu;
  if (name == "vulkan") return BackendKind::Vulkan;
  if (name == "opencl") return BackendKind::OpenCL;
  throw Error(ErrorCode::InvalidArgument, "backend",
              "unknown backend '" + name + "' (expected cpu, vulkan, opencl or auto)");
}

ScalarArg ScalarArg::i32(std::int32_t v) {
  ScalarArg a;
  a.type = Type::Int;
  std::memcpy(&a.bits, &v, 4);
  return a;
}

ScalarArg ScalarArg::f32(float v) {
  ScalarArg a;
  a.type = Type::Float;
  std::memcpy(&a.bits, &v, 4);
  return a;
}

std::int32_t ScalarArg::asInt() const {
  std::int32_t v;
  std::memcpy(&v, &bits, 4);
  return v;
}

float ScalarArg::asFloat() const {
  float v;
  std::memcpy(&v, &bits, 4);
  return v;
}

}  // namespace strand
