// Names the Abaqus exporter (export_deck(..., DeckFormat::kAbaqus, ...)) writes, so callers
// can build a trailer (materials, boundary conditions, a step) that matches the deck.
#pragma once

#include <string>
#include <vector>

#include "core/model/model.h"

namespace mw::io::abaqus {

// Name of the node set holding every exported node, and of the element set of every shell.
inline constexpr const char* kAllNodesSet = "MW_NALL";
inline constexpr const char* kAllShellsSet = "MW_EALL";

// MATERIAL= name of the parts (and shells) that name no material.
inline constexpr const char* kUnnamedMaterial = "MW_MATERIAL";

// MATERIAL= name the exporter gives a part's *SHELL SECTION: "MAT<label>" for a part with a
// material label, else kUnnamedMaterial.
std::string export_material_name(const Part& part);

// The material names the exported deck defines without values (a *MATERIAL line and no
// *ELASTIC: the model holds no elastic constants for them, and the export warns about each),
// in id order. Materials the export carries (core/io/export_materials.h) are not listed. A
// material the trailer (ExportOptions::trailer) defines with *MATERIAL, NAME=... is left to it:
// not written by the export, and no warning for it when it had no values.
std::vector<std::string> export_material_names(const Model& model);

// ELSET= names of the exported parts, one per entry of model.parts (empty for parts with no
// live shell): the part title made a valid, unique Abaqus name ("PART<label>" when the title
// is empty). Thread-safe; deterministic.
std::vector<std::string> export_elset_names(const Model& model);

}  // namespace mw::io::abaqus
