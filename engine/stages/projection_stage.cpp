// The project and deproject stages as pipeline operators: validation from
// ProjectionParams, then the cpu implementation or the shared GPU dispatches.
#include <vector>

#include "cpu/cpu_backend.hpp"
#include "cpu/projection.hpp"
#include "gpu/projection.hpp"
#include "strand/projection.hpp"

namespace strand {
namespace {

const char* prefix(ProjectionView v) {
  return v == ProjectionView::Left ? "left_" : "right_";
}

std::vector<PortSpec> sampleInputs() {
  return {{"points", 3}, {"tangents", 3}, {"normals", 3}, {"binormals", 3}};
}

gpu::CurveSampleImages sampleImages(const StageContext& ctx) {
  return {ctx.input("points"), ctx.input("tangents"), ctx.input("normals"), ctx.input("binormals")};
}

cpu::CurveSamples hostSamples(const gpu::CurveSampleImages& s) {
  return {cpu::hostData(s.points.buffer), cpu::hostData(s.tangents.buffer), cpu::hostData(s.normals.buffer),
          cpu::hostData(s.binormals.buffer), s.points.width * s.points.height};
}

// The packed cameras, uploaded once per frame (48 floats: too many for the
// 128 bytes of push constants Vulkan guarantees).
Buffer uploadCameras(StageContext& ctx, const std::vector<float>& packed) {
  Buffer b = ctx.scratch("cameras", packed.size() * sizeof(float));
  ctx.commands().upload(b, packed.data(), packed.size() * sizeof(float));
  ctx.commands().barrier();
  return b;
}

class ProjectStage final : public Stage {
 public:
  explicit ProjectStage(ProjectionParams params) : params_(params), packed_(params_.packed()) {
    params_.validate();
  }
  std::string name() const override { return "project"; }
  StageSpec setup() const override {
    StageSpec s{sampleInputs(), {}};
    for (ProjectionView v : {ProjectionView::Left, ProjectionView::Right}) {
      const std::string p = prefix(v);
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
  void validate(int, int) const override { params_.validate(); }
  void compute(StageContext& ctx) override {
    const gpu::CurveSampleImages in = sampleImages(ctx);
    gpu::ViewImages views[2];
    for (ProjectionView v : {ProjectionView::Left, ProjectionView::Right}) {
      const std::string p = prefix(v);
      views[v == ProjectionView::Left ? 0 : 1] = {ctx.output(p + "pixel"),      ctx.output(p + "jacobian_u"),
                                                  ctx.output(p + "jacobian_v"), ctx.output(p + "tangent"),
                                                  ctx.output(p + "normal"),     ctx.output(p + "binormal"),
                                                  ctx.output(p + "valid")};
    }
    if (ctx.backend().kind() != BackendKind::Cpu) {
      const Buffer cams = uploadCameras(ctx, packed_);
      gpu::encodeProject(ctx.commands(), in, cams, ProjectionView::Left, params_, views[0]);
      gpu::encodeProject(ctx.commands(), in, cams, ProjectionView::Right, params_, views[1]);
      ctx.commands().barrier();
      return;
    }
    ctx.commands().hostTask([in, v0 = views[0], v1 = views[1], cams = packed_, p = params_] {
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

 private:
  ProjectionParams params_;
  std::vector<float> packed_;
};

class DeprojectStage final : public Stage {
 public:
  explicit DeprojectStage(ProjectionParams params) : params_(params), packed_(params_.packed()) {
    params_.validate();
  }
  std::string name() const override { return "deproject"; }
  StageSpec setup() const override {
    std::vector<PortSpec> in = sampleInputs();
    in.push_back({"left_displacement", 2});
    in.push_back({"right_displacement", 2});
    return {
        in,
        {{"displacement", 3}, {"coefficients", 3}, {"deprojection_residual", 1}, {"deprojection_valid", 1}}};
  }
  void validate(int, int) const override { params_.validate(); }
  void compute(StageContext& ctx) override {
    const gpu::CurveSampleImages in = sampleImages(ctx);
    const DeviceImage& dl = ctx.input("left_displacement");
    const DeviceImage& dr = ctx.input("right_displacement");
    const gpu::DeprojectImages out{ctx.output("displacement"), ctx.output("coefficients"),
                                   ctx.output("deprojection_residual"), ctx.output("deprojection_valid")};
    if (ctx.backend().kind() != BackendKind::Cpu) {
      const Buffer cams = uploadCameras(ctx, packed_);
      gpu::encodeDeproject(ctx.commands(), in, dl, dr, cams, params_, out);
      ctx.commands().barrier();
      return;
    }
    ctx.commands().hostTask([in, dl, dr, out, cams = packed_, p = params_] {
      cpu::deproject(hostSamples(in), cpu::hostData(dl.buffer), cpu::hostData(dr.buffer), cams.data(),
                     static_cast<float>(p.minDepth), static_cast<float>(p.rcond),
                     {cpu::hostData(out.displacement.buffer), cpu::hostData(out.coefficients.buffer),
                      cpu::hostData(out.residual.buffer), cpu::hostData(out.valid.buffer)});
    });
  }

 private:
  ProjectionParams params_;
  std::vector<float> packed_;
};

}  // namespace

std::unique_ptr<Stage> makeProjectStage(const ProjectionParams& params) {
  return std::make_unique<ProjectStage>(params);
}

std::unique_ptr<Stage> makeDeprojectStage(const ProjectionParams& params) {
  return std::make_unique<DeprojectStage>(params);
}

}  // namespace strand
