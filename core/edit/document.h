// The document (issue #14): a deck as loaded plus everything derived from it, and the one place
// where the model changes. Derived data (topology, feature edges, the original surface for
// projection, quality results) is refreshed on request from the model's version stamps,
// incrementally where the change allows (a position-only edit re-evaluates only the moved
// nodes' shells). Every change is an Edit (edit.h) applied through apply(), which returns the
// inverse and records it in the history (unlimited undo/redo, bounded memory) and, when one is
// attached, in the crash-safe journal beside the deck.
//
// Single-threaded use (the editor's UI thread or a script); operations that read the document
// (relax, deform, selection tools) may run their kernels in parallel inside.
//
// SKETCH: the owner of core/edit/document.* may extend this; the signatures below are what
// other modules code against.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.h"
#include "core/edit/edit.h"
#include "core/io/deck.h"
#include "core/model/model.h"
#include "core/topology/topology.h"

namespace mw::quality {
struct Criteria;
class QualityEvaluator;
}  // namespace mw::quality

namespace mw::edit {

class Document {
 public:
  explicit Document(io::Deck deck);
  ~Document();
  Document(Document&&) noexcept;
  Document& operator=(Document&&) noexcept;

  // Reads a deck (core/io/deck_io.h) into a document.
  static Result<Document> open(const std::filesystem::path& path /*, io::ReadOptions */);

  const io::Deck& deck() const;
  const Model& model() const;

  // Derived data, rebuilt or updated when stale (compares the model's Versions with the stamp
  // each was built from).
  const Topology& topology();
  const quality::QualityEvaluator& quality(const quality::Criteria& criteria);

  // Applies `e` (validated first: indices in range, the old values equal the current ones;
  // nothing changes on an error), records it as one undo step (clearing the redo list) and
  // returns its inverse.
  Result<Edit> apply(const Edit& e);
  bool can_undo() const;
  bool can_redo() const;
  Status undo();
  Status redo();

  // Nodes whose positions changed since the model's position version was `since`, ascending;
  // nullopt when that is unknown (too old, or the topology changed since): do a full refresh.
  std::optional<std::vector<std::uint32_t>> nodes_moved_since(std::uint64_t since) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mw::edit
