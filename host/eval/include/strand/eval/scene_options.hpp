// The checks every generated sequence's options share (strand synth-thread,
// strand synth-needle): a frame size within [minSide, maxSide] with an
// aspect ratio between 1:2 and 2:1 (the scenes are laid out on the shorter
// side), and a frame rate in (0, 1000]. Each throws InvalidArgument naming
// the option (--size, --fps).
#pragma once

namespace strand::eval {

void requireSceneSize(int width, int height, int minSide, int maxSide);
void requireSceneFps(double fps);

}  // namespace strand::eval
