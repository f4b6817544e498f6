// strand::Error -> Python exceptions. strand.Error is the base (with .code, a
// strand.ErrorCode, and .context); each ErrorCode has a subclass, which also
// derives from the built-in exception a Python caller would catch for it.
#include <pybind11/pybind11.h>

#include <array>
#include <string>

#include "bindings.hpp"
#include "strand/error.hpp"

namespace py = pybind11;

namespace strand::python {
namespace {

struct ErrorClass {
  ErrorCode code;
  const char* name;
  PyObject* builtin;  // the second base, or nullptr
  PyObject* type = nullptr;
};

// Filled once at import; the classes live as long as the module.
std::array<ErrorClass, 7>& errorClasses() {
  static std::array<ErrorClass, 7> classes{{
      {ErrorCode::InvalidArgument, "InvalidArgument", PyExc_ValueError},
      {ErrorCode::InvalidImage, "InvalidImage", PyExc_ValueError},
      {ErrorCode::BackendUnavailable, "BackendUnavailable", nullptr},
      {ErrorCode::DeviceFailure, "DeviceFailure", nullptr},
      {ErrorCode::CompileFailure, "CompileFailure", nullptr},
      {ErrorCode::Io, "IoError", PyExc_OSError},
      {ErrorCode::Internal, "InternalError", nullptr},
  }};
  return classes;
}

PyObject* baseClass = nullptr;

py::object newClass(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string qualified = std::string("strand.") + name;
  py::dict dict;
  dict["__doc__"] = doc;
  PyObject* type = PyErr_NewException(qualified.c_str(), bases.ptr(), dict.ptr());
  if (!type) throw py::error_already_set();
  py::object cls = py::reinterpret_steal<py::object>(type);
  m.attr(name) = cls;
  return cls;
}

void raise(const Error& e) {
  PyObject* type = baseClass;
  for (const ErrorClass& c : errorClasses())
    if (c.code == e.code()) type = c.type;
  py::object cls = py::reinterpret_borrow<py::object>(type);
  py::object exc = cls(e.what());
  exc.attr("code") = py::cast(e.code());
  exc.attr("context") = e.context();
  PyErr_SetObject(type, exc.ptr());
}

}  // namespace

void bindErrors(py::module_& m) {
  py::enum_<ErrorCode>(m, "ErrorCode", "What kind of failure a strand.Error is (strand::ErrorCode).")
      .value("InvalidArgument", ErrorCode::InvalidArgument)
      .value("InvalidImage", ErrorCode::InvalidImage)
      .value("BackendUnavailable", ErrorCode::BackendUnavailable)
      .value("DeviceFailure", ErrorCode::DeviceFailure)
      .value("CompileFailure", ErrorCode::CompileFailure)
      .value("Io", ErrorCode::Io)
      .value("Internal", ErrorCode::Internal);

  py::object base =
      newClass(m, "Error", py::make_tuple(py::reinterpret_borrow<py::object>(PyExc_RuntimeError)),
               "A failure reported by the engine; .code is a strand.ErrorCode, .context what failed.");
  baseClass = base.ptr();
  for (ErrorClass& c : errorClasses()) {
    py::tuple bases = c.builtin ? py::make_tuple(base, py::reinterpret_borrow<py::object>(c.builtin))
                                : py::make_tuple(base);
    c.type = newClass(m, c.name, bases, "A strand.Error of this ErrorCode.").ptr();
  }

  // For the tests: raises the Error of any code, including those that need a
  // broken driver to happen for real.
  m.def(
      "_raise",
      [](ErrorCode code, const std::string& context, const std::string& message) {
        throw Error(code, context, message);
      },
      py::arg("code"), py::arg("context"), py::arg("message"));

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      raise(e);
    }
  });
}

}  // namespace strand::python
