// Device listing and choice: strand.devices(), strand.Device, strand.DeviceInfo.
#include "device.hpp"

#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "strand/device.hpp"
#include "strand/error.hpp"

namespace py = pybind11;

namespace strand::python {
namespace {

std::string describe(const DeviceInfo& d) {
  return std::string("<strand.DeviceInfo ") + toString(d.backend) + " #" + std::to_string(d.index) + ": " +
         d.name + " (" + d.api + ")>";
}

}  // namespace

Backend& backendOf(Device* device, std::unique_ptr<Backend>& fallback) {
  if (device) return *device->backend;
  fallback = createBackend({"cpu", "", false});
  return *fallback;
}

void bindDevices(py::module_& m) {
  py::class_<DeviceInfo>(m, "DeviceInfo", "Facts about one device, as its driver reports them.")
      .def_property_readonly("backend", [](const DeviceInfo& d) { return std::string(toString(d.backend)); })
      .def_readonly("index", &DeviceInfo::index, "position within its backend's list")
      .def_readonly("name", &DeviceInfo::name)
      .def_readonly("driver", &DeviceInfo::driver)
      .def_readonly("api", &DeviceInfo::api)
      .def_property_readonly("type", [](const DeviceInfo& d) { return std::string(toString(d.type)); })
      .def_readonly("subgroup_size", &DeviceInfo::subgroupSize, "0 when not reported")
      .def_readonly("fp16", &DeviceInfo::fp16)
      .def_readonly("fp64", &DeviceInfo::fp64)
      .def_readonly("float_atomics", &DeviceInfo::floatAtomics)
      .def_readonly("global_memory_bytes", &DeviceInfo::globalMemoryBytes)
      .def_readonly("max_workgroup_invocations", &DeviceInfo::maxWorkgroupInvocations)
      .def_readonly("shared_memory_bytes", &DeviceInfo::sharedMemoryBytes)
      .def_readonly("compute_units", &DeviceInfo::computeUnits)
      .def("__repr__", &describe);

  m.def(
      "devices",
      [](const std::string& backend) {
        py::gil_scoped_release release;
        if (backend.empty()) return enumerateAllDevices();
        return enumerateDevices(parseBackendKind(backend));
      },
      py::arg("backend") = "",
      "Every device of every backend (or of one: 'cpu', 'vulkan', 'opencl'). A backend whose driver is "
      "missing lists nothing.");

  py::class_<Device>(m, "Device",
                     "A device to run on: Device('cpu'), Device('vulkan', 0), Device('opencl', 'pthread'), "
                     "Device('auto') (discrete GPU, then integrated GPU, then cpu).")
      .def(py::init([](const std::string& backend, const py::object& device, bool allowFallback) {
             DeviceRequest request{backend, "", allowFallback};
             if (py::isinstance<py::int_>(device)) {
               const int index = device.cast<int>();
               require(index >= 0, ErrorCode::InvalidArgument, "Device",
                       "index must be >= 0, got " + std::to_string(index));
               request.device = "#" + std::to_string(index);
             } else if (py::isinstance<py::str>(device)) {
               request.device = device.cast<std::string>();
             } else if (!device.is_none()) {
               throw Error(ErrorCode::InvalidArgument, "Device",
                           "device must be an index or a name substring, not " +
                               py::str(py::type::of(device).attr("__name__")).cast<std::string>());
             }
             py::gil_scoped_release release;
             return Device{createBackend(request)};
           }),
           py::arg("backend") = "auto", py::arg("device") = py::none(), py::arg("allow_fallback") = false,
           "backend: cpu | vulkan | opencl | auto; device: index within the backend or a substring of its "
           "name (None: the first); allow_fallback: use the cpu backend when the request fails.")
      .def_property_readonly(
          "info", [](const Device& d) { return d.backend->info(); }, "this device's DeviceInfo")
      .def_property_readonly("backend",
                             [](const Device& d) { return std::string(toString(d.backend->kind())); })
      .def_property_readonly("name", [](const Device& d) { return d.backend->info().name; })
      .def("__repr__", [](const Device& d) {
        const DeviceInfo& i = d.backend->info();
        return std::string("<strand.Device ") + toString(i.backend) + " #" + std::to_string(i.index) + ": " +
               i.name + ">";
      });
}

}  // namespace strand::python
