// The document: derived data refreshed from versions (incremental quality, moved-nodes log,
// the original surface), selections as edits, the observer hook, saving.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "core/edit/document.h"
#include "core/edit/relax_operation.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/relax/surface.h"
#include "tests/edit/edit_test_support.h"
#include "tests/support/test_paths.h"

namespace mw {
namespace {

edit::Edit move_some(const edit::Document& doc, std::uint32_t first, std::uint32_t count, std::uint32_t stride, double d) {
  const Nodes& n = doc.model().nodes;
  std::vector<NodeIndex> idx;
  std::vector<double> x, y, z;
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::uint32_t i = (first + k * stride) % static_cast<std::uint32_t>(n.size());
    idx.push_back(NodeIndex(i));
    x.push_back(n.x[i] + d);
    y.push_back(n.y[i] - d);
    z.push_back(n.z[i] + 0.5 * d);
  }
  auto e = edit::move_nodes_edit(doc, idx, x, y, z);
  REQUIRE(e.ok());
  return std::move(*e);
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_CASE("document: quality after a move is updated incrementally and equals a full evaluation") {
  edit::Document doc = test::small_document();
  const quality::Criteria crash = quality::crash_preset();
  const quality::QualityEvaluator& q0 = doc.quality(crash);
  CHECK(doc.last_quality_update().full);
  CHECK(q0.status().size() == doc.model().shells.size());
  (void)doc.quality(crash);
  CHECK(doc.last_quality_update().shells == 0);  // current: nothing to do
  REQUIRE(doc.apply(move_some(doc, 3, 40, 7, 0.8)).ok());
  REQUIRE(doc.apply(move_some(doc, 100, 20, 3, -0.6)).ok());
  const quality::QualityEvaluator& q = doc.quality(crash);
  CHECK(!doc.last_quality_update().full);
  CHECK(doc.last_quality_update().shells > 0);
  CHECK(doc.last_quality_update().shells < doc.model().shells.size());
  quality::QualityEvaluator full;
  full.evaluate(doc.model(), build_topology(doc.model()), crash);
  CHECK(std::vector(q.status().begin(), q.status().end()) == std::vector(full.status().begin(), full.status().end()));
  CHECK(std::vector(q.failed().begin(), q.failed().end()) == std::vector(full.failed().begin(), full.failed().end()));
  CHECK(std::vector(q.warned().begin(), q.warned().end()) == std::vector(full.warned().begin(), full.warned().end()));
  for (int m = 0; m < quality::kMetricCount; ++m)
    CHECK(test::bytes_of(q.metrics().values[static_cast<std::size_t>(m)]) == test::bytes_of(full.metrics().values[static_cast<std::size_t>(m)]));
  CHECK(q.total().failed == full.total().failed);
  CHECK(q.total().warned == full.total().warned);
  // Other criteria or a topology change: a full evaluation.
  (void)doc.quality(quality::crash_preset(3.0));
  CHECK(doc.last_quality_update().full);
  edit::SetShellFlags del;
  del.shells = {ShellIndex(0)};
  del.old_flags = {doc.model().shells.flags[0]};
  del.new_flags = {kShellDeleted};
  REQUIRE(doc.apply(edit::Edit{"delete", {del}}).ok());
  (void)doc.quality(crash);
  CHECK(doc.last_quality_update().full);
}

TEST_CASE("document: nodes_moved_since follows the position versions within its bound") {
  edit::Document doc = test::small_document({.keep_original_surface = false, .moved_log_entries = 3});
  const std::uint64_t v0 = doc.versions().positions;
  CHECK(doc.nodes_moved_since(v0)->empty());
  const edit::Edit a = move_some(doc, 10, 3, 5, 1.0);  // 10, 15, 20
  REQUIRE(doc.apply(a).ok());
  const std::uint64_t v1 = doc.versions().positions;
  const edit::Edit b = move_some(doc, 12, 2, 3, 1.0);  // 12, 15
  REQUIRE(doc.apply(b).ok());
  CHECK(*doc.nodes_moved_since(v0) == std::vector<std::uint32_t>{10, 12, 15, 20});
  CHECK(*doc.nodes_moved_since(v1) == std::vector<std::uint32_t>{12, 15});
  CHECK(!doc.nodes_moved_since(doc.versions().positions + 1));
  // Undo is a position change like any other.
  REQUIRE(doc.undo().ok());
  CHECK(*doc.nodes_moved_since(v1) == std::vector<std::uint32_t>{12, 15});
  // Selection changes do not touch positions.
  auto sel = edit::select_nodes_edit(doc, std::vector<std::uint8_t>(doc.model().nodes.size(), 1), edit::SelectMode::kReplace);
  const std::uint64_t v3 = doc.versions().positions;
  REQUIRE(doc.apply(*sel).ok());
  CHECK(doc.versions().positions == v3);
  // The log keeps three entries: the first change is forgotten.
  REQUIRE(doc.apply(move_some(doc, 1, 1, 1, 1.0)).ok());
  CHECK(!doc.nodes_moved_since(v0));
  CHECK(doc.nodes_moved_since(v1).has_value());
  // A topology change: everything before is unknown.
  const std::uint64_t v4 = doc.versions().positions;
  edit::SetShellFlags del;
  del.shells = {ShellIndex(2)};
  del.old_flags = {doc.model().shells.flags[2]};
  del.new_flags = {kShellDeleted};
  REQUIRE(doc.apply(edit::Edit{"delete", {del}}).ok());
  CHECK(!doc.nodes_moved_since(v4));
  CHECK(doc.nodes_moved_since(doc.versions().positions)->empty());
}

TEST_CASE("document: the original surface is fitted from the positions as opened") {
  edit::Document doc = test::small_document();
  const std::vector<double> x0 = doc.model().nodes.x;
  REQUIRE(doc.apply(move_some(doc, 5, 30, 11, 0.7)).ok());
  REQUIRE(doc.apply(move_some(doc, 6, 30, 13, 0.4)).ok());
  const relax::OriginalSurface& s = doc.original_surface();
  CHECK(test::bytes_of(s.x) == test::bytes_of(x0));
  CHECK(doc.features().kind.size() == doc.model().nodes.size());
  // After a topology change it is fitted again, from the positions then.
  edit::SetShellFlags del;
  del.shells = {ShellIndex(1)};
  del.old_flags = {doc.model().shells.flags[1]};
  del.new_flags = {kShellDeleted};
  REQUIRE(doc.apply(edit::Edit{"delete", {del}}).ok());
  const std::vector<double> x2 = doc.model().nodes.x;
  REQUIRE(doc.apply(move_some(doc, 7, 30, 5, 0.3)).ok());
  CHECK(test::bytes_of(doc.original_surface().x) == test::bytes_of(x2));
}

TEST_CASE("document: selections, locks and named sets are undoable edits") {
  edit::Document doc = test::small_document({.keep_original_surface = false});
  const std::size_t n = doc.model().nodes.size(), s = doc.model().shells.size();
  std::vector<std::uint8_t> a(n, 0), b(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = i % 2 == 0;
    b[i] = i % 3 == 0;
  }
  REQUIRE(doc.apply(*edit::select_nodes_edit(doc, a, edit::SelectMode::kReplace)).ok());
  CHECK(doc.node_selection() == a);
  REQUIRE(doc.apply(*edit::select_nodes_edit(doc, b, edit::SelectMode::kAdd)).ok());
  for (std::size_t i = 0; i < n; ++i) CHECK(doc.node_selection()[i] == (a[i] || b[i]));
  REQUIRE(doc.apply(*edit::select_nodes_edit(doc, b, edit::SelectMode::kSubtract)).ok());
  for (std::size_t i = 0; i < n; ++i) CHECK(doc.node_selection()[i] == (a[i] && !b[i]));
  REQUIRE(doc.apply(*edit::select_nodes_edit(doc, a, edit::SelectMode::kIntersect)).ok());
  for (std::size_t i = 0; i < n; ++i) CHECK(doc.node_selection()[i] == (a[i] && !b[i]));
  REQUIRE(doc.apply(edit::invert_node_selection_edit(doc)).ok());
  for (std::size_t i = 0; i < n; ++i) CHECK(doc.node_selection()[i] == !(a[i] && !b[i]));
  REQUIRE(doc.apply(*edit::lock_nodes_edit(doc, b, true)).ok());
  CHECK(doc.locked_nodes() == b);
  // Selecting does not touch the lock bit and the other way round.
  for (std::size_t i = 0; i < n; ++i) CHECK(doc.node_selection()[i] == !(a[i] && !b[i]));
  std::vector<std::uint8_t> shells(s, 0);
  shells[1] = shells[4] = 1;
  REQUIRE(doc.apply(*edit::select_shells_edit(doc, shells, edit::SelectMode::kReplace)).ok());
  CHECK(doc.shell_selection() == shells);
  CHECK(!edit::select_nodes_edit(doc, shells, edit::SelectMode::kAdd).ok());  // wrong size
  // Named sets reach the expression language.
  const std::vector<std::uint32_t> members{4, 1, 1};
  REQUIRE(doc.apply(*edit::set_named_set_edit(doc, "rim", edit::SetKind::kShells, members)).ok());
  REQUIRE(doc.named_set("rim") != nullptr);
  CHECK(doc.named_set("rim")->members == std::vector<std::uint32_t>{1, 4});
  const select::Sources src = doc.sources();
  auto sel = select::select_nodes("rim", doc.model(), src);
  REQUIRE(sel.ok());
  std::vector<std::uint8_t> want(n, 0);
  for (std::uint32_t sh : {1u, 4u})
    for (std::uint32_t i : doc.model().shells.nodes[sh]) want[i] = 1;
  CHECK(*sel == want);
  CHECK(!edit::set_named_set_edit(doc, "selected", edit::SetKind::kNodes, members).ok());
  CHECK(!edit::set_named_set_edit(doc, "9lives", edit::SetKind::kNodes, members).ok());
  REQUIRE(doc.apply(*edit::delete_named_set_edit(doc, "rim")).ok());
  CHECK(doc.named_set("rim") == nullptr);
  CHECK(doc.sources().sets.empty());
  REQUIRE(doc.undo().ok());
  CHECK(doc.named_set("rim") != nullptr);
  while (doc.can_undo()) REQUIRE(doc.undo().ok());
  CHECK(doc.node_selection() == std::vector<std::uint8_t>(n, 0));
  CHECK(doc.locked_nodes() == std::vector<std::uint8_t>(n, 0));
}

// A journal stand-in: records what it is told and fails on request.
struct Recorder : edit::DocumentObserver {
  std::vector<std::pair<edit::ApplyKind, std::size_t>> applied;
  int saved = 0;
  bool fail_next = false;
  Status on_applied(const edit::Edit& e, edit::ApplyKind kind) override {
    if (fail_next) {
      fail_next = false;
      return Status(make_error(ErrorCode::kIo, "disk full", "deck.k.journal"));
    }
    applied.push_back({kind, edit::moved_nodes(e).size()});
    return ok_status();
  }
  Status on_saved(const std::filesystem::path&) override {
    ++saved;
    return ok_status();
  }
};

TEST_CASE("document: the observer sees every change; its failure takes the change back") {
  edit::Document doc = test::small_document({.keep_original_surface = false});
  Recorder rec;
  doc.set_observer(&rec);
  REQUIRE(doc.apply(move_some(doc, 0, 5, 1, 1.0)).ok());
  REQUIRE(doc.undo().ok());
  REQUIRE(doc.redo().ok());
  REQUIRE(rec.applied.size() == 3);
  CHECK(rec.applied[0].first == edit::ApplyKind::kApply);
  CHECK(rec.applied[1].first == edit::ApplyKind::kUndo);
  CHECK(rec.applied[2].first == edit::ApplyKind::kRedo);
  const test::Snapshot before = test::snapshot(doc);
  const Versions v = doc.versions();
  rec.fail_next = true;
  auto r = doc.apply(move_some(doc, 9, 5, 2, 1.0));
  REQUIRE(!r.ok());
  CHECK(r.error().message == "disk full");
  CHECK(test::snapshot(doc) == before);
  CHECK(doc.versions().positions == v.positions);
  CHECK(doc.history().undo_count() == 1);
  rec.fail_next = true;
  CHECK(!doc.undo().ok());
  CHECK(test::snapshot(doc) == before);
  CHECK(doc.history().undo_count() == 1);
}

TEST_CASE("document: save after edits writes what the lossless writer writes and reads back") {
  const auto dir = test::output_dir("edit_save");
  const Model m0 = test::small_model();
  for (const char* name : {"sample.k", "sample.bdf"}) {
    CAPTURE(name);
    const auto deck_path = dir / name;
    REQUIRE(io::export_deck(m0, *io::format_from_extension(deck_path), deck_path).ok());
    auto doc = edit::Document::open(deck_path);
    REQUIRE_MESSAGE(doc.ok(), doc.error().to_string());
    Recorder rec;
    doc->set_observer(&rec);
    CHECK(!doc->modified());
    REQUIRE(doc->apply(move_some(*doc, 2, 50, 7, 0.5)).ok());
    edit::SetShellFlags del;
    del.shells = {ShellIndex(3)};
    del.old_flags = {doc->model().shells.flags[3]};
    del.new_flags = {kShellDeleted};
    REQUIRE(doc->apply(edit::Edit{"delete", {del}}).ok());
    CHECK(doc->modified());
    const auto out = dir / (std::string("saved_") + name);
    const auto ref = dir / (std::string("reference_") + name);
    auto saved = doc->save(out);
    REQUIRE_MESSAGE(saved.ok(), saved.error().to_string());
    CHECK(!doc->modified());
    CHECK(rec.saved == 1);
    CHECK(doc->path() == out);
    REQUIRE(io::write_deck(doc->deck(), ref).ok());
    CHECK(read_file(out) == read_file(ref));
    auto back = io::read_deck(out);
    REQUIRE(back.ok());
    REQUIRE(back->model.nodes.size() == doc->model().nodes.size());
    CHECK(back->model.shells.size() == doc->model().shells.size() - 1);
    CHECK(doc->can_undo());  // the history outlives a save (the journal maps the saved numbering)
    for (std::size_t i = 0; i < back->model.nodes.size(); ++i) {
      CHECK(back->model.nodes.x[i] == doctest::Approx(doc->model().nodes.x[i]).epsilon(1e-7));
      CHECK(back->model.nodes.y[i] == doctest::Approx(doc->model().nodes.y[i]).epsilon(1e-7));
    }
    // Saving over the deck it was read from needs in_place, like every output.
    CHECK(!doc->save(deck_path).ok());
  }
}

}  // namespace
}  // namespace mw

namespace mw {
namespace {

// Real decks: relax through the document, undo, and the positions are the deck's again bit for
// bit; redo gives the relaxed ones. The Nastran deck has second-order shells (mid-side nodes
// move with their edges and are part of the edit).
TEST_CASE("document: relax_edit on real decks equals relax(), undone bit for bit") {
  for (const char* rel : {"lsdyna/car6_crash.k", "nastran/wingbox-L2-Order2.bdf"}) {
    CAPTURE(rel);
    const auto path = test::model_path(rel);
    if (!std::filesystem::exists(path)) {
      MESSAGE("skipped " << rel << ": not in ../shared/models");
      continue;
    }
    auto doc = edit::Document::open(path);
    REQUIRE_MESSAGE(doc.ok(), doc.error().to_string());
    const test::Snapshot opened = test::snapshot(*doc);
    relax::RelaxStats stats;
    auto e = edit::relax_edit(*doc, relax::RelaxParams{}, {}, &stats);
    REQUIRE_MESSAGE(e.ok(), e.error().to_string());
    CHECK(test::snapshot(*doc) == opened);  // reading only
    REQUIRE(e->changes.size() == 1);
    const auto& move = std::get<edit::MoveNodes>(e->changes[0]);
    CHECK(move.nodes.size() > 10);
    CHECK(stats.guard_failures_left == 0);
    // On the deck as opened, the document's surface (every patch fitted) gives relax()'s result.
    auto plain = relax::relax(doc->model(), build_topology(doc->model()), relax::RelaxParams{});
    REQUIRE(plain.ok());
    const std::span<const std::uint32_t> moved = raw(std::span<const NodeIndex>(move.nodes));
    CHECK(std::vector<std::uint32_t>(moved.begin(), moved.end()) == plain->nodes);
    CHECK(test::bytes_of(move.new_x) == test::bytes_of(plain->x));
    CHECK(test::bytes_of(move.new_y) == test::bytes_of(plain->y));
    CHECK(test::bytes_of(move.new_z) == test::bytes_of(plain->z));
    if (doc->model().shells.midside.empty() == false) {
      // Some mid-side node moved with its edge.
      std::vector<std::uint8_t> mid(doc->model().nodes.size(), 0);
      for (const auto& m : doc->model().shells.midside)
        for (std::uint32_t i : m)
          if (i != kNoIndex) mid[i] = 1;
      std::size_t moved_mid = 0;
      for (NodeIndex i : move.nodes) moved_mid += mid[i.value];
      CHECK(moved_mid > 0);
    }
    REQUIRE(doc->apply(*e).ok());
    const test::Snapshot relaxed = test::snapshot(*doc);
    CHECK(relaxed != opened);
    REQUIRE(doc->undo().ok());
    CHECK(test::snapshot(*doc) == opened);
    REQUIRE(doc->redo().ok());
    CHECK(test::snapshot(*doc) == relaxed);
  }
}

// After an edit bumps nodes off a flat plate, relax_edit projects them back onto the plate as
// opened; a relaxation that fits the surface to the current positions keeps the bumps.
TEST_CASE("document: relax after edits projects onto the surface as opened") {
  auto bumped = [](edit::Document& doc) {
    std::vector<NodeIndex> idx;
    std::vector<double> x, y, z;
    const Nodes& n = doc.model().nodes;
    const auto& kind = doc.features().kind;
    for (std::uint32_t i = 0; i < n.size(); ++i)
      if (kind[i] == features::NodeKind::kSurface && i % 9 == 0) {
        idx.push_back(NodeIndex(i));
        x.push_back(n.x[i]);
        y.push_back(n.y[i]);
        z.push_back(n.z[i] + 0.3);
      }
    REQUIRE(idx.size() > 5);
    REQUIRE(doc.apply(*edit::move_nodes_edit(doc, idx, x, y, z, "bump")).ok());
    relax::RelaxParams p;
    p.guard = false;  // judge the projection alone
    p.polish = false;
    auto e = edit::relax_edit(doc, p);
    REQUIRE_MESSAGE(e.ok(), e.error().to_string());
    REQUIRE(doc.apply(*e).ok());
    double worst = 0;
    for (NodeIndex i : idx) worst = std::max(worst, std::abs(doc.model().nodes.z[i.value]));
    return worst;
  };
  edit::Document kept = test::small_document({}, generate::Preset::kPlate);
  CHECK(bumped(kept) < 1e-6);
  edit::Document refit = test::small_document({.keep_original_surface = false}, generate::Preset::kPlate);
  CHECK(bumped(refit) > 0.1);
}

}  // namespace
}  // namespace mw

namespace mw {
namespace {

// A deck read through a file mapping, saved over itself twice: the second save must still find
// the text it writes from.
TEST_CASE("document: saving in place twice") {
  const auto src = test::model_path("lsdyna/car6_crash_v3.k");
  if (!std::filesystem::exists(src)) {
    MESSAGE("skipped: car6_crash_v3.k not in ../shared/models");
    return;
  }
  const auto dir = test::output_dir("edit_save_in_place");
  const auto deck = dir / "car6.k";
  std::filesystem::copy_file(src, deck);
  std::filesystem::permissions(deck, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  io::ReadOptions read;
  read.map_min_bytes = 0;  // map every file
  auto doc = edit::Document::open(deck, {}, read);
  REQUIRE_MESSAGE(doc.ok(), doc.error().to_string());
  io::WritePolicy in_place;
  in_place.in_place = true;
  for (int round = 0; round < 2; ++round) {
    CAPTURE(round);
    REQUIRE(doc->apply(move_some(*doc, 3 + round, 20, 11, 0.25)).ok());
    auto saved = doc->save(deck, in_place);
    REQUIRE_MESSAGE(saved.ok(), saved.error().to_string());
    auto back = io::read_deck(deck);
    REQUIRE(back.ok());
    REQUIRE(back->model.nodes.size() == doc->model().nodes.size());
    for (std::size_t i = 0; i < back->model.nodes.size(); i += 7)
      CHECK(back->model.nodes.x[i] == doctest::Approx(doc->model().nodes.x[i]).epsilon(1e-7));
  }
}

}  // namespace
}  // namespace mw
