// The project and deproject stages as pipeline operators: ProjectionParams,
// the cpu implementations and the shared GPU dispatches (gpu/projection.cpp).
#include <vector>

#include "cpu/cpu_backend.hpp"
#include "cpu/projection.hpp"
#include "gpu/projection.hpp"
#include "stages/backend_stage.hpp"
#include "strand/projection.hpp"
#include "strand/stage_registry.hpp"

namespace strand {
namespace {

std::vector<PortSpec> sampleInputs() {
  return {{"points", 3}, {"tangents", 3}, {"normals", 3}, {"binormals", 3}};
}

cpu::CurveSamples hostSamples(const gpu::CurveSampleImages& s) {
  return {cpu::hostData(s.points.buffer), cpu::hostData(s.tangents.buffer), cpu::hostData(s.normals.buffer),
          cpu::hostData(s.binormals.buffer), s.points.width * s.points.height};
}

class ProjectStage final : public BackendStage<ProjectionParams, gpu::encodeProject> {
 public:
  using BackendStage::BackendStage;
  std::string name() const override { return "project"; }
  StageSpec setup() const override {
    StageSpec s{sampleInputs(), {}};
    for (ProjectionView v : {ProjectionView::Left, ProjectionView::Right}) {
      const std::string p = gpu::viewPrefix(v);
      s.outputs.insert(s.outputs.end(), {{p + "pixel", 2},
                                         {p + "jacobian_u", 3},
                                         {p + "jacobian_v", 3},
                                         {p + "tangent", 2},
                                         {p + "normal", 2},
                                         {p + "binormal", 2},
                                         {p + "valid", 1}});
    }
    return s;
  }

 private:
  void computeCpu(StageContext& ctx) override {
    const gpu::CurveSampleImages in = gpu::curveSampleImages(ctx);
    const gpu::ViewImages v0 = gpu::viewImages(ctx, ProjectionView::Left);
    const gpu::ViewImages v1 = gpu::viewImages(ctx, ProjectionView::Right);
    ctx.commands().hostTask([in, v0, v1, cams = params().packed(), p = params()] {
      const cpu::CurveSamples s = hostSamples(in);
      const gpu::ViewImages* vs[2] = {&v0, &v1};
      for (int k = 0; k < 2; ++k) {
        const gpu::ViewImages& o = *vs[k];
        cpu::project(s, cams.data() + k * ProjectionParams::kCameraFloats, static_cast<float>(p.minDepth),
                     {cpu::hostData(o.pixel.buffer), cpu::hostData(o.jacobianU.buffer),
                      cpu::hostData(o.jacobianV.buffer), cpu::hostData(o.tangent.buffer),
                      cpu::hostData(o.normal.buffer), cpu::hostData(o.binormal.buffer),
                      cpu::hostData(o.valid.buffer)});
      }
    });
  }
};

class DeprojectStage final : public BackendStage<ProjectionParams, gpu::encodeDeproject> {
 public:
  using BackendStage::BackendStage;
  std::string name() const override { return "deproject"; }
  StageSpec setup() const override {
    std::vector<PortSpec> in = sampleInputs();
    in.push_back({"left_displacement", 2});
    in.push_back({"right_displacement", 2});
    return {
        in,
        {{"displacement", 3}, {"coefficients", 3}, {"deprojection_residual", 1}, {"deprojection_valid", 1}}};
  }

 private:
  void computeCpu(StageContext& ctx) override {
    const gpu::CurveSampleImages in = gpu::curveSampleImages(ctx);
    const DeviceImage& dl = ctx.input("left_displacement");
    const DeviceImage& dr = ctx.input("right_displacement");
    const gpu::DeprojectImages out = gpu::deprojectImages(ctx);
    ctx.commands().hostTask([in, dl, dr, out, cams = params().packed(), p = params()] {
      cpu::deproject(hostSamples(in), cpu::hostData(dl.buffer), cpu::hostData(dr.buffer), cams.data(),
                     static_cast<float>(p.minDepth), static_cast<float>(p.rcond),
                     {cpu::hostData(out.displacement.buffer), cpu::hostData(out.coefficients.buffer),
                      cpu::hostData(out.residual.buffer), cpu::hostData(out.valid.buffer)});
    });
  }
};

const std::vector<ParamDoc>& projectionParamDocs() {
  static const std::vector<ParamDoc> docs = {
      {"left, right", "fx = fy = 1 at the origin", "the two posed pinhole cameras with OpenCV distortion"},
      {"min-depth", paramText(ProjectionParams{}.minDepth), "samples at camera depth <= this are invalid"},
      {"rcond", paramText(ProjectionParams{}.rcond), "deprojection: QR diagonal threshold, relative"}};
  return docs;
}

}  // namespace

std::unique_ptr<Stage> makeProjectStage(const ProjectionParams& params) {
  return std::make_unique<ProjectStage>(params);
}

std::unique_ptr<Stage> makeDeprojectStage(const ProjectionParams& params) {
  return std::make_unique<DeprojectStage>(params);
}

StageEntry projectStageEntry() {
  StageEntry e;
  e.name = "project";
  e.summary = "3-D curve samples into both views: pixels, Jacobians, projected frames";
  e.params = projectionParamDocs();
  e.make = [](const std::any& p) { return makeProjectStage(paramsFromAny<ProjectionParams>(p, "project")); };
  e.benches.push_back({"project", "stereo", "W x H curve samples in front of the bench rig (Msamples/s)",
                       [](const BenchRequest& r) {
                         BenchCase c;
                         c.inputs = r.inputs->curveSamples(r.width, r.height);
                         c.stages.push_back(makeProjectStage(
                             r.paramsFor<ProjectionParams>("project", r.inputs->projection())));
                         c.timed = {"project"};
                         c.readback = {"left_pixel"};
                         return c;
                       },
                       "Mpoints/s"});
  return e;
}

StageEntry deprojectStageEntry() {
  StageEntry e;
  e.name = "deproject";
  e.summary = "per-view 2-D displacements of curve samples back to one 3-D displacement";
  e.params = projectionParamDocs();
  e.make = [](const std::any& p) {
    return makeDeprojectStage(paramsFromAny<ProjectionParams>(p, "deproject"));
  };
  e.benches.push_back({"deproject", "stereo", "W x H curve samples with constant displacements (Msamples/s)",
                       [](const BenchRequest& r) {
                         BenchCase c;
                         c.inputs = r.inputs->curveSamples(r.width, r.height);
                         c.inputs["left_displacement"] = Image(r.width, r.height, 2, 0.5f);
                         c.inputs["right_displacement"] = Image(r.width, r.height, 2, -0.25f);
                         c.stages.push_back(makeDeprojectStage(
                             r.paramsFor<ProjectionParams>("deproject", r.inputs->projection())));
                         c.timed = {"deproject"};
                         c.readback = {"displacement"};
                         return c;
                       },
                       "Mpoints/s"});
  return e;
}

}  // namespace strand
