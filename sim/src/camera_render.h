#pragma once
// Private to the sim target: one camera's view of a compiled scene into an RgbImage, through a
// renderer slot the caller keeps (a thread_local one per kind of scene, so a render context made
// for one scene serves the next). A failed render drops the slot's renderer.

#include <memory>
#include <string>
#include <utility>

#include <mujoco/mujoco.h>

#include "stoft/perception/image.h"
#include "stoft/sim/render.h"

namespace stoft::sim {

inline bool render_named_camera(std::unique_ptr<OffscreenRenderer>& renderer, const mjModel& model,
                                mjData& data, const std::string& camera, perception::RgbImage* image,
                                std::string* why) {
  if (!renderer) renderer = OffscreenRenderer::create(model, why);
  if (!renderer) return false;
  Image frame;
  if (!renderer->render_camera(model, data, mj_name2id(&model, mjOBJ_CAMERA, camera.c_str()), &frame,
                               why)) {
    renderer.reset();
    return false;
  }
  image->width = frame.width;
  image->height = frame.height;
  image->rgb = std::move(frame.rgb);
  return true;
}

}  // namespace stoft::sim
