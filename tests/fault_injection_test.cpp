// Fault injection (issue 13, "Soak and faults"): a Backend decorator
// (support/faulty_backend.hpp) fails on demand as drivers fail: the device
// lost mid-frame, a program that does not build, an allocation that fails,
// a readback that times out. For each, on every backend: the error is a
// strand::Error of the right code that says what failed; the Pipeline is torn
// down without a hang, a crash or a leaked device buffer; a rebuilt Pipeline
// (on a new Backend after a lost device) gives exactly the results of an
// undisturbed run; and the frames a host loop wrote before the fault stay
// whole, with no temporary file left.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "core/device_memory_budget.hpp"
#include "strand/frames_in_flight.hpp"
#include "strand/io/float_tiff.hpp"
#include "strand/io/image_io.hpp"
#include "strand/io/output_folder.hpp"
#include "strand/pipeline.hpp"
#include "strand/stages.hpp"
#include "support/faulty_backend.hpp"
#include "support/test_support.hpp"

namespace strand {
namespace {

namespace fs = std::filesystem;
using test::Fault;
using test::FaultyBackend;

constexpr int kW = 128, kH = 96, kFrames = 5;

Image frameOf(int f) {
  Image img(kW, kH, 1);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const float cy = 48.0f + 18.0f * std::sin(0.05f * static_cast<float>(x) + 0.4f * static_cast<float>(f));
      const float d = (static_cast<float>(y) - cy) / 2.0f;
      img.row(y)[x] = 0.15f + 0.7f * std::exp(-d * d);
    }
  }
  return img;
}

std::unique_ptr<Pipeline> frangiBlur(Backend& backend) {
  PipelineOptions o;
  o.readback = {"vesselness", "blurred_direction"};
  auto p = std::make_unique<Pipeline>(backend, kW, kH, o);
  p->add(makeFrangiStage({})).add(makeDirectionalBlurStage({}));
  return p;
}

// Frames [first, last) through a fresh pipeline, two in flight.
std::vector<FrameResult> run(Backend& backend, int first, int last) {
  auto p = frangiBlur(backend);
  std::vector<FrameResult> out;
  FramesInFlight<int> inFlight(2, [&](int&, FrameResult& r) { out.push_back(std::move(r)); });
  for (int f = first; f < last; ++f) inFlight.submit(*p, frameOf(f), f);
  inFlight.drain(*p);
  return out;
}

void expectSame(const std::vector<FrameResult>& a, const std::vector<FrameResult>& b, int offset = 0) {
  ASSERT_LE(b.size() + static_cast<std::size_t>(offset), a.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    for (const auto& [port, img] : b[i].outputs) {
      EXPECT_EQ(test::maxAbsDiff(a[i + static_cast<std::size_t>(offset)].outputs.at(port), img), 0.0f)
          << "frame " << i + static_cast<std::size_t>(offset) << " port " << port;
    }
  }
}

struct Case {
  Fault fault;
  int after;          // opportunities skipped before the fault fires
  ErrorCode code;     // the error it must give
  const char* words;  // what the message must say
};

// Program builds and allocations happen while the first frame is set up and
// recorded; a lost device and a timeout strike a frame in the middle of the run.
const Case kCases[] = {
    {Fault::DeviceLost, 2, ErrorCode::DeviceFailure, "VK_ERROR_DEVICE_LOST"},
    {Fault::ProgramBuild, 0, ErrorCode::CompileFailure, "program build failed"},
    {Fault::Allocation, 3, ErrorCode::DeviceFailure, "VK_ERROR_OUT_OF_DEVICE_MEMORY"},
    {Fault::ReadbackTimeout, 2, ErrorCode::DeviceFailure, "did not complete in time"},
};

TEST(FaultInjection, EachFaultIsAClearErrorAndARebuiltPipelineWorksAgain) {
  for (BackendKind kind : test::availableBackends()) {
    std::string why;
    auto plain = test::makeBackend(kind, &why);
    ASSERT_NE(plain, nullptr) << why;
    const std::vector<FrameResult> reference = run(*plain, 0, kFrames);
    ASSERT_EQ(reference.size(), static_cast<std::size_t>(kFrames));
    plain.reset();

    for (const Case& c : kCases) {
      SCOPED_TRACE(std::string(toString(kind)) + ", " + test::toString(c.fault));
      auto faulty = std::make_unique<FaultyBackend>(test::makeBackend(kind, &why));
      const DeviceMemoryBudget& budget = *deviceMemoryBudget(faulty->inner());
      faulty->arm(c.fault, c.after);
      std::vector<FrameResult> before;
      try {
        before = run(*faulty, 0, kFrames);
        ADD_FAILURE() << "the fault did not surface";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), c.code) << e.what();
        EXPECT_NE(std::string(e.what()).find(c.words), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(toString(kind)), std::string::npos)
            << "the error names the backend: " << e.what();
      }
      EXPECT_EQ(faulty->fired(), 1) << "the fault fires once";
      EXPECT_EQ(budget.liveBytes(), 0u) << "the torn-down pipeline left device buffers";

      if (faulty->lost()) {
        // A lost device stays lost: a new pipeline on it fails cleanly too.
        EXPECT_THROW(run(*faulty, 0, 1), Error);
        faulty = std::make_unique<FaultyBackend>(test::makeBackend(kind, &why));
      }
      const std::vector<FrameResult> again = run(*faulty, 0, kFrames);
      expectSame(reference, again);
    }
  }
}

// A timeout leaves the pipeline usable without a rebuild: the next frames
// come back as in an undisturbed run.
TEST(FaultInjection, APipelineGoesOnAfterAReadbackTimeout) {
  for (BackendKind kind : test::availableBackends()) {
    SCOPED_TRACE(toString(kind));
    std::string why;
    FaultyBackend faulty(test::makeBackend(kind, &why));
    const std::vector<FrameResult> reference = run(faulty, 0, kFrames);
    auto p = frangiBlur(faulty);
    EXPECT_EQ(test::maxAbsDiff(p->wait(p->submit(frameOf(0))).outputs.at("vesselness"),
                               reference[0].outputs.at("vesselness")),
              0.0f);
    faulty.arm(Fault::ReadbackTimeout);
    const std::uint64_t id = p->submit(frameOf(1));
    EXPECT_THROW(p->wait(id), Error);
    for (int f = 2; f < kFrames; ++f) {
      const FrameResult r = p->wait(p->submit(frameOf(f)));
      for (const auto& [port, img] : r.outputs)
        EXPECT_EQ(test::maxAbsDiff(reference[static_cast<std::size_t>(f)].outputs.at(port), img), 0.0f)
            << port;
    }
  }
}

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The command line's sequence loop (FramesInFlight, one float TIFF per frame
// through the atomic writer), with the device lost at frame 3 of 6: frames
// 0 and 1, written before the loss surfaced, are whole and exact; frame 2's
// file from an earlier run is unchanged; nothing else is in the folder.
TEST(FaultInjection, FramesWrittenBeforeALostDeviceStayWholeAndNoTemporaryIsLeft) {
  for (BackendKind kind : test::availableBackends()) {
    SCOPED_TRACE(toString(kind));
    const fs::path dir =
        fs::temp_directory_path() / ("strand_fault_" + std::to_string(::getpid()) + "_" + toString(kind));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const auto file = [&](int f) { return dir / io::frameFileName(f, "vesselness", ".tif"); };
    const Image old(kW, kH, 1, 0.25f);
    io::writeFloatTiff(file(2).string(), old);
    const std::string oldBytes = bytesOf(file(2));

    std::string why;
    auto plain = test::makeBackend(kind, &why);
    ASSERT_NE(plain, nullptr) << why;
    const std::vector<FrameResult> reference = run(*plain, 0, 6);
    plain.reset();

    FaultyBackend faulty(test::makeBackend(kind, &why));
    faulty.arm(Fault::DeviceLost, 3);  // the 4th submit: frame 3
    int written = 0;
    try {
      auto p = frangiBlur(faulty);
      FramesInFlight<int> inFlight(2, [&](int& f, FrameResult& r) {
        io::writeFloatTiff(file(f).string(), r.outputs.at("vesselness"));
        ++written;
      });
      for (int f = 0; f < 6; ++f) inFlight.submit(*p, frameOf(f), f);
      inFlight.drain(*p);
      ADD_FAILURE() << "the lost device did not surface";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::DeviceFailure) << e.what();
    }
    EXPECT_EQ(written, 2);
    for (int f = 0; f < 2; ++f) {
      const Image back = io::readFloatTiffFile(file(f).string());
      EXPECT_EQ(test::maxAbsDiff(back, reference[static_cast<std::size_t>(f)].outputs.at("vesselness")),
                0.0f);
    }
    EXPECT_EQ(bytesOf(file(2)), oldBytes) << "an older output was changed";
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    const std::vector<std::string> expected{file(0).filename().string(), file(1).filename().string(),
                                            file(2).filename().string()};
    EXPECT_EQ(names, expected) << "a temporary or a partial frame was left";
    fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace strand
