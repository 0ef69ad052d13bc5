// Resolving the coordinate systems of a Nastran deck to basic: CORD2x through their reference
// system RID, CORD1x through the grids that define them, in dependency order. Internal to
// core/io/nastran.
#pragma once

#include <cstdint>
#include <string>
#include <span>
#include <vector>

#include "core/base/result.h"
#include "core/io/deck.h"
#include "core/io/nastran/nastran_parse.h"
#include "core/model/labels.h"

namespace mw::io::nastran {

// The grids of the deck as read, before transformation to basic.
struct RawGrids {
  const Label* cp = nullptr;  // per node: CP (0 = basic), GRDSET default applied
  const double *x = nullptr, *y = nullptr, *z = nullptr;  // per node: coordinates in its CP system
  const LabelMap* map = nullptr;  // node label -> index
};

// Resolves `coords` (in card order) into `systems` (same order) and `cid_map` (CID ->
// index). Errors: duplicate CID (kDuplicate), RID / grid / CP naming nothing (kReference),
// a chain of references that returns to itself (kParse, the chain in the details), points
// that do not define a system (kParse). Each error names the card's file and line.
Status resolve_coordinate_systems(const std::vector<ParsedBlock::Coord>& coords, const RawGrids& grids,
                                  const std::vector<SourceFile>& files, std::span<const CardSpan> cards,
                                  std::vector<CoordinateSystem>& systems, LabelMap& cid_map);

// "file:line" of a card, for messages.
std::string card_location(const std::vector<SourceFile>& files, const CardSpan& span);

}  // namespace mw::io::nastran
