// The journal and the Document: replay through apply/undo/redo (with the mirrors of the
// session's undo/redo stacks and the shell remap after a save), and DocumentJournal, the
// observer that journals every step and starts a fresh journal after a save. Format:
// docs/journal.md.
#include <algorithm>
#include <bit>
#include <map>
#include <string>
#include <vector>

#include "core/edit/journal.h"
#include "core/io/deck_io.h"

namespace mw::edit {

namespace fs = std::filesystem;

// --- replay ------------------------------------------------------------------------------------

namespace {

// Session shell index -> index in the saved deck, where the session had deleted `deleted`
// (sorted) at the save: the writers leave deleted shells out, so later shells move down.
struct ShellRemap {
  std::vector<std::uint32_t> deleted;

  bool empty() const { return deleted.empty(); }
  bool is_deleted(std::uint32_t k) const { return std::binary_search(deleted.begin(), deleted.end(), k); }
  std::uint32_t map(std::uint32_t k) const {
    return k - static_cast<std::uint32_t>(std::lower_bound(deleted.begin(), deleted.end(), k) - deleted.begin());
  }

  // Maps every shell index of `e`; an index of a shell deleted at the save is an error (the
  // saved deck does not have it), except in named sets of the base record, where it is dropped.
  Status apply(Edit& e, bool base) const {
    if (deleted.empty()) return ok_status();
    auto gone = [](std::uint32_t k) {
      return make_error(ErrorCode::kUnsupported, "shell index " + std::to_string(k) +
                                                     " was deleted when the deck was saved: the saved deck does not have it");
    };
    for (Change& c : e.changes) {
      if (auto* f = std::get_if<SetShellFlags>(&c)) {
        for (ShellIndex& k : f->shells) {
          if (is_deleted(k.value)) return gone(k.value);
          k.value = map(k.value);
        }
      } else if (auto* as = std::get_if<AppendShells>(&c)) {
        as->first.value = map(as->first.value);
      } else if (auto* ns = std::get_if<SetNamedSet>(&c)) {
        if (ns->kind != SetKind::kShells) continue;
        for (std::vector<std::uint32_t>* v : {&ns->old_members, &ns->new_members}) {
          std::vector<std::uint32_t> out;
          out.reserve(v->size());
          for (std::uint32_t k : *v) {
            if (!is_deleted(k)) out.push_back(map(k));
            else if (!base) return gone(k);
          }
          *v = std::move(out);
        }
      }
    }
    return ok_status();
  }
};

// The base record turned into an edit of `doc` as opened: from its current positions, flags and
// named sets to the recorded ones (nodes and shells not listed: flags 0), deleted shells left out.
Result<Edit> base_to_edit(const Document& doc, const Edit& base, const ShellRemap& remap) {
  const Model& m = doc.model();
  std::vector<std::uint8_t> node_target(m.nodes.size(), 0), shell_target(m.shells.size(), 0);
  std::map<std::string, std::pair<SetKind, std::vector<std::uint32_t>>> sets;
  MoveNodes moves;  // where the deck's text did not keep the session's bits
  auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  for (const Change& c : base.changes) {
    if (const auto* mv = std::get_if<MoveNodes>(&c)) {
      for (std::size_t k = 0; k < mv->nodes.size(); ++k) {
        const std::uint32_t n = mv->nodes[k].value;
        if (n >= m.nodes.size()) return make_error(ErrorCode::kParse, "base record: node index beyond the deck's nodes");
        if (bits(m.nodes.x[n]) == bits(mv->new_x[k]) && bits(m.nodes.y[n]) == bits(mv->new_y[k]) &&
            bits(m.nodes.z[n]) == bits(mv->new_z[k]))
          continue;
        moves.nodes.push_back(NodeIndex(n));
        moves.old_x.push_back(m.nodes.x[n]);
        moves.old_y.push_back(m.nodes.y[n]);
        moves.old_z.push_back(m.nodes.z[n]);
        moves.new_x.push_back(mv->new_x[k]);
        moves.new_y.push_back(mv->new_y[k]);
        moves.new_z.push_back(mv->new_z[k]);
      }
    } else if (const auto* f = std::get_if<SetNodeFlags>(&c)) {
      for (std::size_t k = 0; k < f->nodes.size(); ++k) {
        if (f->nodes[k].value >= m.nodes.size())
          return make_error(ErrorCode::kParse, "base record: node index beyond the deck's nodes");
        node_target[f->nodes[k].value] = f->new_flags[k];
      }
    } else if (const auto* sf = std::get_if<SetShellFlags>(&c)) {
      for (std::size_t k = 0; k < sf->shells.size(); ++k) {
        const std::uint32_t s = sf->shells[k].value;
        if (sf->new_flags[k] & kShellDeleted) continue;  // not in the saved deck
        const std::uint32_t to = remap.map(s);
        if (to >= m.shells.size()) return make_error(ErrorCode::kParse, "base record: shell index beyond the deck's shells");
        shell_target[to] = sf->new_flags[k];
      }
    } else if (const auto* ns = std::get_if<SetNamedSet>(&c)) {
      Edit one;
      one.changes.emplace_back(*ns);
      if (Status st = remap.apply(one, true); !st) return st.take_error();
      sets[ns->name] = {ns->kind, std::move(std::get<SetNamedSet>(one.changes[0]).new_members)};
    } else {
      return make_error(ErrorCode::kParse, "base record: holds a change other than moves, flags and named sets");
    }
  }
  Edit e;
  e.description = "positions, selections, locks and named sets as saved";
  if (!moves.nodes.empty()) e.changes.emplace_back(std::move(moves));
  SetNodeFlags nf;
  for (std::uint32_t k = 0; k < m.nodes.size(); ++k)
    if (m.nodes.flags[k] != node_target[k]) {
      nf.nodes.push_back(NodeIndex(k));
      nf.old_flags.push_back(m.nodes.flags[k]);
      nf.new_flags.push_back(node_target[k]);
    }
  if (!nf.nodes.empty()) e.changes.emplace_back(std::move(nf));
  SetShellFlags sf;
  for (std::uint32_t k = 0; k < m.shells.size(); ++k)
    if (m.shells.flags[k] != shell_target[k]) {
      sf.shells.push_back(ShellIndex(k));
      sf.old_flags.push_back(m.shells.flags[k]);
      sf.new_flags.push_back(shell_target[k]);
    }
  if (!sf.shells.empty()) e.changes.emplace_back(std::move(sf));
  for (const auto& [name, kind_members] : doc.named_sets())
    if (!sets.count(name)) {
      SetNamedSet del;
      del.name = name;
      del.kind = kind_members.kind;
      del.existed_before = true;
      del.old_members = kind_members.members;
      e.changes.emplace_back(std::move(del));
    }
  for (auto& [name, kind_members] : sets) {
    SetNamedSet ns;
    ns.name = name;
    ns.kind = kind_members.first;
    ns.exists_after = true;
    ns.new_members = std::move(kind_members.second);
    std::sort(ns.new_members.begin(), ns.new_members.end());
    ns.new_members.erase(std::unique(ns.new_members.begin(), ns.new_members.end()), ns.new_members.end());
    if (const NamedSelection* had = doc.named_set(name)) {
      if (had->kind == ns.kind && had->members == ns.new_members) continue;
      ns.existed_before = true;
      ns.old_members = had->members;
    }
    e.changes.emplace_back(std::move(ns));
  }
  return e;
}

}  // namespace

Result<JournalSummary> replay(Document& doc, const fs::path& path, const DeckFingerprint& expected) {
  const std::string file = path.string();
  ShellRemap remap;  // shells deleted at the save the journal follows (the writers leave them out)
  // Mirrors, by step id, of the session's undo/redo stacks (0: a step from before the journal,
  // which the recovered history does not hold) and of the document's. An undo or redo goes
  // through the document's history when its top is that same step, else its edit is applied.
  std::vector<std::uint64_t> session_undo, session_redo, doc_undo, doc_redo;
  std::uint64_t next_id = 1;
  auto sync_caps = [&] {  // the history may drop its oldest steps past its memory cap
    const History& h = doc.history();
    while (doc_undo.size() > h.undo_count()) doc_undo.erase(doc_undo.begin());
    while (doc_redo.size() > h.redo_count()) doc_redo.erase(doc_redo.begin());
  };
  auto fail = [&](std::uint64_t index, RecordKind kind, const Error& why) -> Status {
    Error e = make_error(why.code, "replaying record " + std::to_string(index) + " (" + record_kind_name(kind) +
                                       ") failed: " + why.message, file);
    e.details = why.details;
    return e;
  };
  auto apply_new = [&](const Edit& e, std::uint64_t id) -> Status {
    Result<Edit> r = doc.apply(e);
    if (!r) return r.take_error();
    doc_undo.push_back(id);
    doc_redo.clear();
    sync_caps();
    return ok_status();
  };
  return read_journal(path, expected, [&](std::uint64_t index, RecordKind kind, Edit&& e) -> Status {
    if (kind == RecordKind::kBase) {
      for (const Change& c : e.changes)
        if (const auto* sf = std::get_if<SetShellFlags>(&c))
          for (std::size_t k = 0; k < sf->shells.size(); ++k)
            if (sf->new_flags[k] & kShellDeleted) remap.deleted.push_back(sf->shells[k].value);
      std::sort(remap.deleted.begin(), remap.deleted.end());
      remap.deleted.erase(std::unique(remap.deleted.begin(), remap.deleted.end()), remap.deleted.end());
      Result<Edit> b = base_to_edit(doc, e, remap);
      if (!b) return fail(index, kind, b.error());
      if (b->empty()) return ok_status();
      if (Status s = apply_new(*b, next_id++); !s) return fail(index, kind, s.error());
      return ok_status();
    }
    if (Status s = remap.apply(e, false); !s) return fail(index, kind, s.error());
    switch (kind) {
      case RecordKind::kApply: {
        const std::uint64_t id = next_id++;
        if (Status s = apply_new(e, id); !s) return fail(index, kind, s.error());
        session_undo.push_back(id);
        session_redo.clear();
        return ok_status();
      }
      case RecordKind::kUndo:
      case RecordKind::kRedo: {
        const bool undo = kind == RecordKind::kUndo;
        std::vector<std::uint64_t>& from = undo ? session_undo : session_redo;
        std::vector<std::uint64_t>& to = undo ? session_redo : session_undo;
        const std::uint64_t step = from.empty() ? 0 : from.back();
        if (!from.empty()) from.pop_back();
        to.push_back(step);
        std::vector<std::uint64_t>& doc_from = undo ? doc_undo : doc_redo;
        std::vector<std::uint64_t>& doc_to = undo ? doc_redo : doc_undo;
        if (step != 0 && !doc_from.empty() && doc_from.back() == step) {
          Status s = undo ? doc.undo() : doc.redo();
          if (!s) return fail(index, kind, s.error());
          doc_to.push_back(doc_from.back());
          doc_from.pop_back();
          if (Status c = check_edit_result(doc.model(), e); !c) return fail(index, kind, c.error());
          return ok_status();
        }
        // A step the recovered history does not hold (from before the journal): its edit.
        if (e.empty())
          return fail(index, kind, make_error(ErrorCode::kUnsupported,
                                              "the step is from before the journal and the record carries no edit"));
        if (Status s = apply_new(e, next_id++); !s) return fail(index, kind, s.error());
        return ok_status();
      }
      case RecordKind::kBase: break;
    }
    return fail(index, kind, make_error(ErrorCode::kInternal, "unknown record kind"));
  });
}

// --- DocumentJournal -----------------------------------------------------------------------

namespace {

RecordKind record_kind(ApplyKind k) {
  switch (k) {
    case ApplyKind::kApply: return RecordKind::kApply;
    case ApplyKind::kUndo: return RecordKind::kUndo;
    case ApplyKind::kRedo: return RecordKind::kRedo;
  }
  return RecordKind::kApply;
}

// The deck's file list without its text: what deck_output_paths needs.
io::DeckSource file_layout(const io::DeckSource& src) {
  io::DeckSource layout;
  layout.format = src.format;
  for (const io::SourceFile& f : src.files) layout.files.push_back({f.path, f.include_name, f.parent, f.include_line, {}, nullptr});
  return layout;
}

// What the saved deck does not keep: the exact bits of nodes moved since the deck text was read
// (its number fields may round them), flags (nonzero ones) and named sets.
Edit base_of(const Document& doc, std::uint64_t positions_at_open) {
  const Model& m = doc.model();
  Edit e;
  e.description = "state not kept in the deck";
  MoveNodes mv;
  // Position versions only grow within one model: a smaller one means the save reopened the
  // deck (Document::save after a renumbering), so the positions are the saved text's own.
  const bool reopened = doc.versions().positions < positions_at_open;
  const std::optional<std::vector<std::uint32_t>> moved =
      reopened ? std::optional<std::vector<std::uint32_t>>(std::vector<std::uint32_t>{})
               : doc.nodes_moved_since(positions_at_open);
  auto keep = [&](std::uint32_t k) {
    mv.nodes.push_back(NodeIndex(k));
    for (auto [to, from] : {std::pair{&mv.new_x, &m.nodes.x}, std::pair{&mv.new_y, &m.nodes.y}, std::pair{&mv.new_z, &m.nodes.z}})
      to->push_back((*from)[k]);
  };
  if (moved) {
    for (std::uint32_t k : *moved)
      if (k < m.nodes.size()) keep(k);
  } else {  // the log does not reach back to the open: every node
    for (std::uint32_t k = 0; k < m.nodes.size(); ++k) keep(k);
  }
  mv.old_x = mv.new_x;  // not used: replay compares with the deck as reopened
  mv.old_y = mv.new_y;
  mv.old_z = mv.new_z;
  if (!mv.nodes.empty()) e.changes.emplace_back(std::move(mv));
  SetNodeFlags nf;
  for (std::uint32_t k = 0; k < m.nodes.size(); ++k)
    if (m.nodes.flags[k]) {
      nf.nodes.push_back(NodeIndex(k));
      nf.old_flags.push_back(0);
      nf.new_flags.push_back(m.nodes.flags[k]);
    }
  if (!nf.nodes.empty()) e.changes.emplace_back(std::move(nf));
  SetShellFlags sf;
  for (std::uint32_t k = 0; k < m.shells.size(); ++k)
    if (m.shells.flags[k]) {
      sf.shells.push_back(ShellIndex(k));
      sf.old_flags.push_back(0);
      sf.new_flags.push_back(m.shells.flags[k]);
    }
  if (!sf.shells.empty()) e.changes.emplace_back(std::move(sf));
  for (const auto& [name, set] : doc.named_sets()) {
    SetNamedSet ns;
    ns.name = name;
    ns.kind = set.kind;
    ns.exists_after = true;
    ns.new_members = set.members;
    e.changes.emplace_back(std::move(ns));
  }
  return e;
}

}  // namespace

DocumentJournal::DocumentJournal(Document& doc, Journal j, bool explicit_path, std::uint64_t positions_at_open)
    : doc_(&doc),
      journal_(std::move(j)),
      layout_(file_layout(doc.deck().source)),
      explicit_path_(explicit_path),
      positions_at_open_(positions_at_open) {}

Result<std::unique_ptr<DocumentJournal>> DocumentJournal::start(Document& doc, const std::optional<fs::path>& journal) {
  if (!journal && doc.path().empty())
    return make_error(ErrorCode::kInvalidArgument, "journal: the document has no deck path; give a journal path");
  const fs::path path = journal ? *journal : journal_path_for(doc.path());
  Result<Journal> j = Journal::create(path, fingerprint(doc.deck().source));
  if (!j) return j.take_error();
  std::unique_ptr<DocumentJournal> dj(new DocumentJournal(doc, std::move(*j), journal.has_value(), doc.versions().positions));
  doc.set_observer(dj.get());
  return dj;
}

Result<std::unique_ptr<DocumentJournal>> DocumentJournal::recover(Document& doc, const std::optional<fs::path>& journal,
                                                                  JournalSummary* summary) {
  if (!journal && doc.path().empty())
    return make_error(ErrorCode::kInvalidArgument, "journal: the document has no deck path; give a journal path");
  const fs::path path = journal ? *journal : journal_path_for(doc.path());
  const DeckFingerprint fp = fingerprint(doc.deck().source);
  const std::uint64_t positions_at_open = doc.versions().positions;
  doc.set_observer(nullptr);  // the replayed steps are in the journal already
  Result<JournalSummary> s = replay(doc, path, fp);
  if (!s) return s.take_error();
  Result<Journal> j = Journal::open_append(path, fp);
  if (!j) return j.take_error();
  if (summary) *summary = *s;
  std::unique_ptr<DocumentJournal> dj(new DocumentJournal(doc, std::move(*j), journal.has_value(), positions_at_open));
  doc.set_observer(dj.get());
  return dj;
}

Status DocumentJournal::on_applied(const Edit& applied, ApplyKind kind) {
  return journal_.append(record_kind(kind), applied);
}

Status DocumentJournal::on_saved(const fs::path& written) {
  // The saved deck as a reader will find it: each file where write_deck put it, or, for an
  // include outside the main file's folder, where it was.
  const std::vector<fs::path> out = io::deck_output_paths(layout_, written);
  io::DeckSource saved = layout_;
  for (std::size_t i = 0; i < saved.files.size(); ++i)
    if (!out[i].empty()) saved.files[i].path = out[i];
  Result<DeckFingerprint> fp = fingerprint_on_disk(saved);
  if (!fp) {
    Error e = fp.take_error();
    e.message = "saved, but the journal cannot fingerprint the saved deck: " + e.message;
    return e;
  }
  const Model& m = doc_->model();
  std::uint64_t live_shells = 0;
  for (std::uint8_t f : m.shells.flags) live_shells += (f & kShellDeleted) ? 0 : 1;
  fp->node_count = m.nodes.size();
  fp->shell_count = live_shells;  // writers leave deleted shells out (replay maps them out of later records)
  const Edit base = base_of(*doc_, positions_at_open_);
  const fs::path next = explicit_path_ ? journal_.path() : journal_path_for(written);
  if (Status s = journal_.on_saved(next, *fp, &base, m.nodes.size(), m.shells.size()); !s) return s;
  layout_ = std::move(saved);
  if (doc_->versions().positions < positions_at_open_) positions_at_open_ = doc_->versions().positions;
  return ok_status();
}

Result<RecoveryProbe> probe_recovery_at(const fs::path& deck_path, const std::optional<fs::path>& journal) {
  Result<io::Deck> deck = io::read_deck(deck_path);
  if (!deck) return deck.take_error();
  return probe_recovery(*deck, journal ? journal : std::optional<fs::path>(journal_path_for(deck_path)));
}

}  // namespace mw::edit
