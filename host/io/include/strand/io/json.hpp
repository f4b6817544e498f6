// The project's one JSON entry point, for writing and reading: nlohmann-json.
// strand::io::Json is nlohmann::ordered_json rather than nlohmann::json so
// that an object keeps its keys in insertion order: the command outputs and
// bench files list their fields in the order the code sets them (stage,
// backend, device, ...), which a sorted std::map would scramble.
//
// Doubles are written in their shortest form that reads back to the same
// double. NaN and infinities have no JSON spelling and are written as null.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace strand::io {

using Json = nlohmann::ordered_json;

// j.dump(indent) for the project's outputs, except that bytes in strings that
// are not UTF-8 (a Linux file name is any bytes) are written as U+FFFD:
// Json::dump would throw there, failing the whole command after its work.
std::string dumpJson(const Json& j, int indent = -1);

// A float widened to the double with the float's shortest decimal spelling
// (0.08f -> 0.08, not 0.07999999821186066): a plain float-to-double
// conversion would print digits the float never had.
double jsonFloat(float v);

}  // namespace strand::io
