#include "opencl/opencl_backend.hpp"

#include <utility>

#include "gpu/embedded_programs.hpp"
#include "opencl/opencl_buffer.hpp"
#include "opencl/opencl_command_list.hpp"
#include "opencl/opencl_context.hpp"
#include "opencl/opencl_device.hpp"
#include "opencl/opencl_kernel.hpp"
#include "strand/error.hpp"

namespace strand::opencl {

namespace {

class ClBackend final : public Backend, public HasDeviceMemoryBudget {
 public:
  explicit ClBackend(std::shared_ptr<DeviceContext> device) : device_(std::move(device)) {}

  const DeviceInfo& info() const override { return device_->info; }

  Buffer createBuffer(std::size_t bytes) override {
    return opencl::createBuffer(device_->context.get(), *device_->memoryBudget, bytes);
  }

  const DeviceMemoryBudget& memoryBudget() const override { return *device_->memoryBudget; }

  std::unique_ptr<CommandList> createCommandList() override {
    return std::make_unique<ClCommandList>(device_);
  }

  void compile(const std::string& program, const std::string& entry,
               std::array<std::uint32_t, 2> local) override {
    (void)prepareKernel(*device_, program, entry, local);
  }

  std::vector<std::string> programEntries() const override {
    std::vector<std::string> out;
    for (const auto& row : gpu::programEntryTable())
      out.push_back(std::string(row.program) + "/" + row.entry);
    return out;
  }

  bool owns(const Buffer& buffer) const override {
    const auto* cl = dynamic_cast<const ClBuffer*>(buffer.impl());
    return cl != nullptr && cl->context == device_->context.get();
  }

  cl_context context() const { return device_->context.get(); }

 private:
  std::shared_ptr<DeviceContext> device_;
};

}  // namespace

cl_context contextOf(Backend& backend) {
  const auto* cl = dynamic_cast<const ClBackend*>(&backend);
  require(cl != nullptr, ErrorCode::InvalidArgument, "opencl: wrapBuffer",
          std::string("the backend is ") + toString(backend.kind()) + ", not opencl");
  return cl->context();
}

std::unique_ptr<Backend> makeBackend(std::shared_ptr<DeviceContext> device) {
  return std::make_unique<ClBackend>(std::move(device));
}

std::vector<DeviceInfo> enumerate(std::string* why) {
  std::vector<DeviceInfo> out;
  for (auto& record : listDevices(why)) out.push_back(std::move(record.info));
  return out;
}

std::unique_ptr<Backend> create(int index) {
  std::string why;
  auto records = listDevices(&why);
  if (index < 0 || static_cast<std::size_t>(index) >= records.size()) {
    std::string found;
    for (const auto& r : records) {
      found +=
          std::string(found.empty() ? "" : "; ") + "#" + std::to_string(r.info.index) + " " + r.info.name;
    }
    throw Error(ErrorCode::BackendUnavailable, "opencl: create",
                "no OpenCL device #" + std::to_string(index) + " (" +
                    (records.empty() ? "none found: " + why : "found: " + found) + ")");
  }
  DeviceRecord& record = records[static_cast<std::size_t>(index)];
  return makeBackend(createDeviceContext(record.platform, record.device, std::move(record.info)));
}

}  // namespace strand::opencl
