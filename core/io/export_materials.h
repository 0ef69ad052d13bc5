// Which of a model's materials a cross-format export can write, and what it loses. Shared by
// the four exporters so that every target carries the same materials and gives the same
// warnings: one per material naming it and what is lost.
//
// Every target has isotropic linear elasticity with density (LS-DYNA *MAT_ELASTIC, Nastran
// MAT1, Radioss /MAT/ELAST, Abaqus *MATERIAL + *ELASTIC + *DENSITY), so that is what is carried:
// exactly for elastic source materials, as the elastic part only (a loss, warned) for
// plasticity and rigid models, not at all where the model holds no Young's modulus. Values are
// the deck's own numbers in its own units, never converted; nothing is ever made up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/base/diagnostics.h"
#include "core/model/model.h"

namespace mw::io {

enum class MaterialCarry : std::uint8_t {
  kExact,        // an isotropic elastic source material: nothing lost
  kElasticOnly,  // E, nu, rho written; the rest of the model (plasticity, rigidity ...) lost
  kNotCarried,   // no elastic constants known: the target gets the material's id without values
};

struct ExportMaterial {
  Label id = kNoLabel;  // MID / mat_ID written; Abaqus names it "MAT<id>" ("MATM<-id>" below 0)
  std::string title;    // the source's title or Abaqus NAME= (may be empty)
  std::string keyword;  // the source's keyword ("*MAT_PIECEWISE_LINEAR_PLASTICITY", "MAT1"); empty: none
  // Deck units as read; NaN = not in the source (then not written).
  double youngs_modulus = 0, poisson_ratio = 0, density = 0;
  MaterialCarry carry = MaterialCarry::kNotCarried;
  std::size_t warning = SIZE_MAX;  // index of this material's warning in the list given, if any
};

struct ExportMaterialPlan {
  std::vector<ExportMaterial> materials;  // in id order, each once
  // Per part: index into `materials`, kNoIndex where the part is not written.
  std::vector<std::uint32_t> of_part;
  // Index of the entry made for parts that name no material (id above every other), or kNoIndex.
  std::uint32_t unnamed = kNoIndex;
};

// Plans the materials of the parts with written[p] != 0 (written.size() == model.parts.size()),
// plus one for shells naming no part when orphans is set. Adds one warning per material that is
// not carried exactly (and one for the parts that name no material) to `warnings`, in words for
// the target `target_name` ("Abaqus"). needs_density: the target's solver needs a density
// (explicit LS-DYNA / Radioss), so a material without one is reported too.
ExportMaterialPlan plan_export_materials(const Model& model, std::span<const std::uint8_t> written, bool orphans,
                                         const char* target_name, bool needs_density, Diagnostics& warnings);

// Parts holding at least one live shell: the parts an export writes.
std::vector<std::uint8_t> parts_with_shells(const Model& model);

// The Abaqus name of an exported material: "MAT<id>" ("MATM<-id>" for a negative id).
std::string abaqus_material_name(Label id);

}  // namespace mw::io
