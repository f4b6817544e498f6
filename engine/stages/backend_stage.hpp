// The part every stage shares: it owns the stage's Params (validated on
// construction and against the frame size), and holds the one cpu/GPU
// branch. The GPU backends record the stage with its encoder (engine/gpu/,
// the same dispatches for vulkan and opencl); the cpu backend runs the
// stage's host tasks, written in computeCpu.
#pragma once

#include <utility>

#include "strand/stage.hpp"

namespace strand {

template <class Params, void (*Encode)(StageContext&, const Params&)>
class BackendStage : public Stage {
 public:
  explicit BackendStage(Params params) : params_(std::move(params)) { params_.validate(); }
  void validate(int width, int height) const override {
    if constexpr (requires { params_.validate(width, height); }) {
      params_.validate(width, height);
    } else {
      params_.validate();  // the parameters do not depend on the frame size
    }
  }
  std::any parameters() const final { return params_; }
  void compute(StageContext& ctx) final {
    if (ctx.backend().kind() == BackendKind::Cpu) {
      computeCpu(ctx);
    } else {
      Encode(ctx, params_);
    }
  }

 protected:
  // Records the stage's host tasks into ctx.commands().
  virtual void computeCpu(StageContext& ctx) = 0;
  const Params& params() const { return params_; }

 private:
  Params params_;
};

}  // namespace strand
