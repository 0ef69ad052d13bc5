#include "core/io/abaqus/abaqus_records.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "core/io/text_fields.h"

namespace mw::io::abaqus {

namespace {

constexpr const char* kAxisName[3] = {"x", "y", "z"};
// Blocks smaller than this are parsed on the calling thread; bigger ones in chunks of about
// kChunkBytes. Both depend only on the text, so chunking (and any result) is thread-count free.
constexpr std::uint64_t kParallelMinBytes = 256 * 1024;
constexpr std::uint64_t kChunkBytes = 512 * 1024;
constexpr std::size_t kMaxRecordNodes = 1024;
// Warnings of one kind kept per chunk (the rest are only counted).
constexpr std::size_t kMaxChunkWarnings = 32;

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// Calls f(token_begin, token_end) for each comma-separated field of line [b, e), trimmed.
template <class F>
void for_each_field(std::string_view text, std::uint64_t b, std::uint64_t e, F&& f) {
  const char* s = text.data();
  std::uint64_t p = b;
  while (true) {
    std::uint64_t q = p;
    while (q < e && s[q] != ',') ++q;
    std::uint64_t tb = p, te = q;
    while (tb < te && blank(s[tb])) ++tb;
    while (te > tb && blank(s[te - 1])) --te;
    if (!f(tb, te)) return;
    if (q >= e) return;
    p = q + 1;
  }
}

Error parse_error(const BlockContext& ctx, std::string msg, std::uint64_t offset) {
  return error_at(ErrorCode::kParse, std::move(msg), *ctx.file_name, ctx.text, offset, ctx.keyword);
}

// Chunk boundaries inside [begin, end): line starts; for element blocks only after a data line
// that does not end with a comma, which always ends a record.
std::vector<std::uint64_t> chunk_bounds(std::string_view text, std::uint64_t begin, std::uint64_t end,
                                        bool records) {
  std::vector<std::uint64_t> b{begin};
  const std::uint64_t size = end - begin;
  if (size >= kParallelMinBytes) {
    const std::uint64_t n = std::min<std::uint64_t>(size / kChunkBytes + 1, 4096);
    for (std::uint64_t k = 1; k < n; ++k) {
      std::uint64_t t = begin + size * k / n;
      if (t <= b.back()) continue;
      // Next line start at or after t.
      LineSpan ls = line_at(text, t - 1);
      std::uint64_t pos = ls.next;
      if (records) {
        while (pos < end) {
          ls = line_at(text, pos);
          pos = ls.next;
          const std::string_view line = text.substr(ls.begin, ls.end - ls.begin);
          if (classify_line(line) == LineKind::kData && !ends_with_comma(line)) break;
        }
      }
      if (pos < end && pos > b.back()) b.push_back(pos);
    }
  }
  b.push_back(end);
  return b;
}

template <class Rows>
void append_rows(Rows& dst, Rows& src);

template <>
void append_rows(NodeRows& d, NodeRows& s) {
  d.label.insert(d.label.end(), s.label.begin(), s.label.end());
  d.x.insert(d.x.end(), s.x.begin(), s.x.end());
  d.y.insert(d.y.end(), s.y.begin(), s.y.end());
  d.z.insert(d.z.end(), s.z.begin(), s.z.end());
  d.offset.insert(d.offset.end(), s.offset.begin(), s.offset.end());
}

template <>
void append_rows(ElementRows& d, ElementRows& s) {
  d.label.insert(d.label.end(), s.label.begin(), s.label.end());
  d.offset.insert(d.offset.end(), s.offset.begin(), s.offset.end());
  d.corners.insert(d.corners.end(), s.corners.begin(), s.corners.end());
  d.midside.insert(d.midside.end(), s.midside.begin(), s.midside.end());
  if (!s.node_begin.empty()) {
    if (d.node_begin.empty()) d.node_begin.push_back(0);
    const std::uint32_t base = d.node_begin.back();
    for (std::size_t i = 1; i < s.node_begin.size(); ++i) d.node_begin.push_back(base + s.node_begin[i]);
    d.nodes.insert(d.nodes.end(), s.nodes.begin(), s.nodes.end());
  }
}

// Runs parse(chunk_begin, chunk_end, rows, warnings) over chunks and joins the results in text
// order. The first error in text order wins.
template <class Rows, class Parse>
Status run_chunks(const BlockContext& ctx, std::uint64_t begin, std::uint64_t end, bool records, Rows& out,
                  std::vector<PendingWarning>* warnings, Parse&& parse) {
  const std::vector<std::uint64_t> bounds = chunk_bounds(ctx.text, begin, end, records);
  const std::size_t n = bounds.size() - 1;
  if (n == 1) {
    std::vector<PendingWarning> w;
    Status st = parse(bounds[0], bounds[1], out, w);
    if (warnings) warnings->insert(warnings->end(), w.begin(), w.end());
    return st;
  }
  std::vector<Rows> rows(n);
  std::vector<std::vector<PendingWarning>> warns(n);
  std::vector<std::optional<Error>> errors(n);
  auto body = [&](std::size_t i) {
    Status st = parse(bounds[i], bounds[i + 1], rows[i], warns[i]);
    if (!st) errors[i] = st.take_error();
  };
  if (ctx.parallel) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
    });
  } else {
    for (std::size_t i = 0; i < n; ++i) body(i);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (warnings) warnings->insert(warnings->end(), warns[i].begin(), warns[i].end());
    if (errors[i]) return std::move(*errors[i]);
    if (i == 0 && out.size() == 0)
      out = std::move(rows[0]);
    else
      append_rows(out, rows[i]);
    rows[i] = Rows{};  // release memory early
  }
  return ok_status();
}

}  // namespace

Status read_node_line(const BlockContext& ctx, std::uint64_t begin, std::uint64_t end, NodeLine& out) {
  out = NodeLine{};
  const std::string_view text = ctx.text;
  std::optional<Error> err;
  int k = 0;
  for_each_field(text, begin, end, [&](std::uint64_t tb, std::uint64_t te) {
    const std::string_view tok = text.substr(tb, te - tb);
    if (k == 0) {
      out.label = {tok, tb};
      if (tok.empty()) {
        err = parse_error(ctx, "node label (field 1) is blank", tb);
        return false;
      }
    } else if (k <= 3) {
      out.coord[k - 1] = {tok, tb};
      out.coord_fields = k;
      if (!tok.empty() && !parse_finite_real(tok, out.xyz[k - 1])) {
        err = parse_error(ctx,
                          "field " + std::to_string(k + 1) + " (" + kAxisName[k - 1] + " coordinate): " +
                              real_problem(tok),
                          tb);
        return false;
      }
    }
    ++k;
    return true;
  });
  if (err) return std::move(*err);
  out.field_count = k;
  return ok_status();
}

Status parse_node_block(const BlockContext& ctx, std::uint64_t begin, std::uint64_t end, NodeRows& out,
                        std::vector<PendingWarning>& warnings) {
  auto parse = [&ctx](std::uint64_t b, std::uint64_t e, NodeRows& rows, std::vector<PendingWarning>& w) -> Status {
    const std::string_view text = ctx.text;
    const std::size_t estimate = static_cast<std::size_t>((e - b) / 40 + 1);
    rows.label.reserve(rows.label.size() + estimate);
    rows.x.reserve(rows.x.size() + estimate);
    rows.y.reserve(rows.y.size() + estimate);
    rows.z.reserve(rows.z.size() + estimate);
    rows.offset.reserve(rows.offset.size() + estimate);
    NodeLine nl;
    std::size_t extra = 0;
    for (std::uint64_t pos = b; pos < e;) {
      const LineSpan ls = line_at(text, pos);
      pos = ls.next;
      const LineKind kind = classify_line(text.substr(ls.begin, ls.end - ls.begin));
      if (kind != LineKind::kData) continue;
      Status st = read_node_line(ctx, ls.begin, ls.end, nl);
      if (!st) return st;
      Label lbl = 0;
      if (!parse_label(nl.label.text, lbl))
        return parse_error(ctx, "node label " + quote_excerpt(nl.label.text) + " " + label_problem(nl.label.text),
                           nl.label.offset);
      // Fields 5-7 are the optional normal direction; more than that is not Abaqus syntax.
      if (nl.field_count > 7 && extra++ < kMaxChunkWarnings)
        w.push_back({ctx.file_index, ls.begin, ctx.keyword,
                     "node " + std::to_string(lbl) + ": fields after the 7th are ignored"});
      rows.label.push_back(lbl);
      rows.x.push_back(nl.xyz[0]);
      rows.y.push_back(nl.xyz[1]);
      rows.z.push_back(nl.xyz[2]);
      rows.offset.push_back(ls.begin);
    }
    return ok_status();
  };
  return run_chunks(ctx, begin, end, false, out, &warnings, parse);
}

Status read_element_record(const BlockContext& ctx, std::uint64_t begin, std::uint64_t limit,
                           const ElementTypeInfo& info, ElementRecord& rec) {
  const std::string_view text = ctx.text;
  rec.nodes.clear();
  rec.begin = begin;
  LineSpan ls = line_at(text, begin);
  bool first = true;
  while (true) {
    bool continues = false;
    for_each_field(text, ls.begin, ls.end, [&](std::uint64_t tb, std::uint64_t te) {
      const RecordToken t{text.substr(tb, te - tb), tb};
      if (first) {
        rec.label = t;
        first = false;
      } else {
        rec.nodes.push_back(t);
      }
      return true;
    });
    rec.content_end = ls.end;
    rec.end = ls.next;
    // A trailing comma leaves an empty last field: it only marks a continued record.
    if (ends_with_comma(text.substr(ls.begin, ls.end - ls.begin)) && !rec.nodes.empty() &&
        rec.nodes.back().text.empty()) {
      rec.nodes.pop_back();
      continues = true;
    }
    if (rec.nodes.size() > kMaxRecordNodes)
      return parse_error(ctx, "element record has more than " + std::to_string(kMaxRecordNodes) + " node fields",
                         ls.begin);
    const bool complete = info.nodes > 0 && rec.nodes.size() >= static_cast<std::size_t>(info.nodes);
    if (!continues || complete) break;
    // Continuation: the next data line (comment lines may sit in between).
    std::uint64_t pos = ls.next;
    bool found = false;
    while (pos < limit) {
      const LineSpan nx = line_at(text, pos);
      const LineKind k = classify_line(text.substr(nx.begin, nx.end - nx.begin));
      if (k == LineKind::kKeyword) break;
      pos = nx.next;
      if (k == LineKind::kData) {
        ls = nx;
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  // Other known types: a record that stops short (no continuation comma) was cut before its
  // node list; blank fields stay allowed (grounded springs), and connectors may omit their
  // grounded second node.
  if (!info.shell && info.nodes > 0 && !info.optional_nodes && rec.nodes.size() < static_cast<std::size_t>(info.nodes))
    return parse_error(ctx,
                       "truncated data line: element " + quote_excerpt(rec.label.text) + " has " +
                           std::to_string(rec.nodes.size()) + " node fields; this type takes " +
                           std::to_string(info.nodes),
                       rec.content_end);
  if (info.shell) {
    const std::size_t want = static_cast<std::size_t>(info.nodes);
    if (rec.nodes.size() < want) {
      std::string msg = "truncated data line: node field " + std::to_string(rec.nodes.size() + 1) + " of " +
                        std::to_string(want) + " is missing (element " + quote_excerpt(rec.label.text) + ")";
      return parse_error(ctx, std::move(msg), rec.content_end);
    }
    if (rec.nodes.size() > want)
      return parse_error(ctx,
                         "element " + quote_excerpt(rec.label.text) + " has " + std::to_string(rec.nodes.size()) +
                             " node fields; this type takes " + std::to_string(want),
                         rec.nodes[want].offset);
  }
  return ok_status();
}

Status parse_element_block(const BlockContext& ctx, std::uint64_t begin, std::uint64_t end,
                           const ElementTypeInfo& info, ElementRows& out) {
  auto parse = [&ctx, &info](std::uint64_t b, std::uint64_t e, ElementRows& rows,
                             std::vector<PendingWarning>&) -> Status {
    const std::string_view text = ctx.text;
    const bool second_order = info.shell && info.nodes > info.corners;
    const std::size_t estimate = static_cast<std::size_t>((e - b) / 32 + 1);
    rows.label.reserve(rows.label.size() + estimate);
    rows.offset.reserve(rows.offset.size() + estimate);
    if (info.shell) rows.corners.reserve(rows.corners.size() + estimate);
    if (second_order) rows.midside.reserve(rows.midside.size() + estimate);
    if (!info.shell && rows.node_begin.empty()) rows.node_begin.push_back(0);
    ElementRecord rec;
    for (std::uint64_t pos = b; pos < e;) {
      const LineSpan ls = line_at(text, pos);
      const LineKind kind = classify_line(text.substr(ls.begin, ls.end - ls.begin));
      if (kind != LineKind::kData) {
        pos = ls.next;
        continue;
      }
      Status st = read_element_record(ctx, ls.begin, e, info, rec);
      if (!st) return st;
      pos = rec.end;
      Label lbl = 0;
      if (!parse_label(rec.label.text, lbl))
        return parse_error(ctx, "element label " + quote_excerpt(rec.label.text) + " " + label_problem(rec.label.text),
                           rec.label.offset);
      auto node_label = [&](std::size_t k, Label& n) -> Status {
        if (parse_label(rec.nodes[k].text, n)) return ok_status();
        const std::string what = rec.nodes[k].text.empty() ? "is blank"
                                                            : quote_excerpt(rec.nodes[k].text) + " " +
                                                                  label_problem(rec.nodes[k].text) + " (a node label)";
        return parse_error(ctx, "element " + std::to_string(lbl) + ": node field " + std::to_string(k + 1) + " " + what,
                           rec.nodes[k].offset);
      };
      if (info.shell) {
        std::array<Label, 4> c{kNoLabel, kNoLabel, kNoLabel, kNoLabel};
        for (int k = 0; k < info.corners; ++k)
          if (Status s = node_label(static_cast<std::size_t>(k), c[static_cast<std::size_t>(k)]); !s) return s;
        if (info.corners == 3) c[3] = c[2];
        rows.corners.push_back(c);
        if (second_order) {
          std::array<Label, 4> m{kNoLabel, kNoLabel, kNoLabel, kNoLabel};
          for (int k = info.corners; k < info.nodes; ++k)
            if (Status s = node_label(static_cast<std::size_t>(k), m[static_cast<std::size_t>(k - info.corners)]); !s)
              return s;
          rows.midside.push_back(m);
        }
      } else {
        // Other elements: blank node fields are allowed (grounded connectors and springs).
        for (std::size_t k = 0; k < rec.nodes.size(); ++k) {
          if (rec.nodes[k].text.empty()) continue;
          Label n = 0;
          if (Status s = node_label(k, n); !s) return s;
          rows.nodes.push_back(n);
        }
        rows.node_begin.push_back(static_cast<std::uint32_t>(rows.nodes.size()));
      }
      rows.label.push_back(lbl);
      rows.offset.push_back(ls.begin);
    }
    return ok_status();
  };
  return run_chunks(ctx, begin, end, true, out, nullptr, parse);
}

}  // namespace mw::io::abaqus
