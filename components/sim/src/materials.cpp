#include "milepost/sim/world.hpp"

namespace milepost::sim {
namespace {

struct MaterialRow {
  Material material;
  const char* name;
  MaterialProperties properties;
};

// Reflectivities at 905 nm, from the usual survey values: dark asphalt ~0.1, concrete ~0.25,
// fresh white paint ~0.55; retroreflective markers and sign sheeting return far more than their
// Lambertian albedo toward the source, which the intensity model treats separately.
const MaterialRow kTable[] = {
    {Material::Asphalt, "asphalt", {0.10f, 0.25f, false}},
    {Material::Concrete, "concrete", {0.25f, 0.20f, false}},
    {Material::PaintWhite, "paint_white", {0.55f, 0.15f, false}},
    {Material::PaintYellow, "paint_yellow", {0.45f, 0.15f, false}},
    {Material::BottsDot, "botts_dot", {0.70f, 0.10f, true}},
    {Material::WornPaint, "worn_paint", {0.30f, 0.35f, false}},
    {Material::Grass, "grass", {0.30f, 0.40f, false}},
    {Material::Soil, "soil", {0.20f, 0.30f, false}},
    {Material::Gravel, "gravel", {0.22f, 0.35f, false}},
    {Material::Metal, "metal", {0.40f, 0.30f, false}},
    {Material::ConcreteBarrier, "concrete_barrier", {0.30f, 0.20f, false}},
    {Material::Vegetation, "vegetation", {0.35f, 0.45f, false}},
    {Material::Building, "building", {0.25f, 0.35f, false}},
    {Material::Vehicle, "vehicle", {0.20f, 0.50f, false}},
    {Material::SignFace, "sign_face", {0.80f, 0.10f, true}},
};

}  // namespace

const char* material_name(Material m) {
  const auto i = static_cast<size_t>(m);
  return i < sizeof(kTable) / sizeof(kTable[0]) ? kTable[i].name : "unknown";
}

const MaterialProperties& material_properties(Material m) {
  const auto i = static_cast<size_t>(m);
  return i < sizeof(kTable) / sizeof(kTable[0]) ? kTable[i].properties : kTable[0].properties;
}

}  // namespace milepost::sim
