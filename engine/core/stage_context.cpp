#include "strand/error.hpp"
#include "strand/stage.hpp"

namespace strand {

StageContext::StageContext(Backend& backend, CommandList& commands, int width, int height,
                           std::map<std::string, DeviceImage>& ports, std::map<std::string, Buffer>& scratch,
                           std::string stageName)
    : backend_(backend),
      commands_(commands),
      width_(width),
      height_(height),
      ports_(ports),
      scratch_(scratch),
      stageName_(std::move(stageName)) {}

const DeviceImage& StageContext::input(const std::string& port) const {
  auto it = ports_.find(port);
  require(it != ports_.end(), ErrorCode::Internal, stageName_, "input port '" + port + "' is not connected");
  return it->second;
}

const DeviceImage& StageContext::output(const std::string& port) const {
  auto it = ports_.find(port);
  require(it != ports_.end(), ErrorCode::Internal, stageName_, "output port '" + port + "' is not allocated");
  return it->second;
}

Buffer StageContext::scratch(const std::string& key, std::size_t bytes) {
  auto it = scratch_.find(key);
  if (it == scratch_.end() || it->second.bytes() < bytes) {
    Buffer b = backend_.createBuffer(bytes);
    scratch_[key] = b;
    return b;
  }
  return it->second;
}

}  // namespace strand
