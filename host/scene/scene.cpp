#include "scene/scene.h"

namespace stokes {

const char* material_type_name(MaterialType t) {
  switch (t) {
    case MaterialType::kDiffuse: return "diffuse";
    case MaterialType::kConductor: return "conductor";
    case MaterialType::kDielectric: return "dielectric";
    case MaterialType::kEmitter: return "emitter";
    case MaterialType::kPolarizer: return "polarizer";
    case MaterialType::kRetarder: return "retarder";
    case MaterialType::kRotator: return "rotator";
    case MaterialType::kFilter: return "filter";
    case MaterialType::kFluorescent: return "fluorescent";
    case MaterialType::kPlastic: return "plastic";
  }
  return "unknown";
}

Bounds3 Scene::bounds() const {
  Bounds3 b;
  for (const glm::vec3& p : positions) b.expand(p);
  return b;
}

}  // namespace stokes
