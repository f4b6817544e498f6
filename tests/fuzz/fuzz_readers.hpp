// What each fuzz target does with one input, by target name: the fuzz
// targets (fuzz_<name>.cpp) and the replay of the committed corpora
// (tests/fuzz_corpus_test.cpp) run the same code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_input.hpp"
#include "strand/eval/needle_eval.hpp"
#include "strand/geometry/rig_io.hpp"
#include "strand/io/flo_io.hpp"
#include "strand/io/float_tiff.hpp"
#include "strand/io/image_header.hpp"
#include "strand/io/image_io.hpp"
#include "strand/tracking/needle/kinematics_io.hpp"

namespace strand::fuzz {

// The image targets lower the pixel cap to 2^22 so that the run's
// allocation limits (tests/fuzz/run-fuzzer) hold for anything admitted.
constexpr std::uint64_t kFuzzMaxImagePixels = std::uint64_t{1} << 22;

// Image decoding as every command reads an image (io::readGrey): the
// regular-file check, the pixel cap from the header (PNG, JPEG, BMP, PNM,
// TIFF), the JPEG end marker, then OpenCV's decoders and the grey
// conversion; and the header reader alone.
inline void runImage(const std::uint8_t* data, std::size_t size) {
  static const InputFile file(".img");
  const std::string& path = file.write(data, size);
  expectReadOrBadInput([&] { io::readImageHeaderExtent(path); });
  expectReadOrBadInput([&] { io::readGrey(path); });
}

// The 32-bit float TIFF reader (libtiff): the tag and strip checks made
// before any allocation.
inline void runFloatTiff(const std::uint8_t* data, std::size_t size) {
  static const InputFile file(".tif");
  const std::string& path = file.write(data, size);
  expectReadOrBadInput([&] { io::readFloatTiffFile(path); });
}

// The Middlebury .flo reader: tag, width, height, payload.
inline void runFlo(const std::uint8_t* data, std::size_t size) {
  static const InputFile file(".flo");
  const std::string& path = file.write(data, size);
  expectReadOrBadInput([&] { io::readFlo(path); });
}

// Every FileStorage file Strand reads, through the checked opener (regular
// file, size cap, nesting limit): camera, rig and mirror files and the
// needle kinematics' calibration. FileStorage picks the format from the
// extension, so the input's first byte does: '<' XML, '{' JSON, else YAML.
inline void runCalibration(const std::uint8_t* data, std::size_t size) {
  static const InputFile xml(".xml"), json(".json"), yml(".yml");
  const InputFile& file = size > 0 && data[0] == '<' ? xml : size > 0 && data[0] == '{' ? json : yml;
  const std::string& path = file.write(data, size);
  expectReadOrBadInput([&] { geometry::readCamera(path); });
  expectReadOrBadInput([&] { geometry::readRig(path); });
  expectReadOrBadInput([&] { geometry::readMirror(path); });
  expectReadOrBadInput([&] { tracking::needle::readKinematicParams(path); });
}

// The needle tracker's CSVs: the actuator feedback (t_capture, t_arrival,
// length_mm, angle_deg, any column order) and the frame capture times.
inline void runNeedleCsv(const std::uint8_t* data, std::size_t size) {
  static const InputFile file(".csv");
  const std::string& path = file.write(data, size);
  expectReadOrBadInput([&] { tracking::needle::readFeedbackCsv(path); });
  expectReadOrBadInput([&] { tracking::needle::readFrameTimesCsv(path); });
}

// eval-needle's JSON Lines: track-needle's track and synth-needle's truth.
// (The thread tracker has no JSONL reader yet; its truth is written only.)
inline void runNeedleJsonl(const std::uint8_t* data, std::size_t size) {
  static const InputFile file(".jsonl");
  const std::string& path = file.write(data, size);
  expectReadOrBadInput([&] { eval::readNeedleTrack(path); });
  expectReadOrBadInput([&] { eval::readNeedleTruth(path); });
}

struct Target {
  const char* name;  // fuzz_<name>, corpus/<name>/
  void (*run)(const std::uint8_t*, std::size_t);
};

inline constexpr Target kTargets[] = {
    {"image", runImage},
    {"float_tiff", runFloatTiff},
    {"flo", runFlo},
    {"calibration", runCalibration},
    {"needle_csv", runNeedleCsv},
    {"needle_jsonl", runNeedleJsonl},
};

}  // namespace strand::fuzz
