// `meshwright render`: draws a deck headless (offscreen Vulkan, lavapipe when no GPU) to a PNG
// an engineer can put in a report: part colours or a scalar field through the colour map with
// its legend, feature lines and free edges, quality glyphs, and optionally the element-ID image
// (index + 1 as little-endian RGBA bytes, lossless PNG).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <tuple>
#include <vector>

#include "core/edit/document.h"
#include "core/features/features.h"
#include "core/io/text_fields.h"
#include "core/model/units.h"
#include "core/quality/criteria.h"
#include "core/quality/evaluator.h"
#include "core/quality/metrics.h"
#include "core/select/selection.h"
#include "core/topology/topology.h"
#include "editor/cli/cli_checks.h"
#include "editor/cli/cli_common.h"
#include "editor/cli/cli_json.h"
#include "editor/common/fields.h"
#include "editor/common/png_write.h"
#include "core/camera/camera.h"
#include "core/camera/image_size.h"
#include "engine/context.h"
#include "engine/legend.h"
#include "engine/renderer.h"
#include "engine/target.h"


namespace mw::cli {

namespace {

bool write_png_atomic(const std::string& path, std::uint32_t w, std::uint32_t h, const std::vector<std::uint8_t>& rgba,
                      const io::WritePolicy& policy) {
  std::string error;
  if (editor::write_image_atomic(path, w, h, rgba, error, policy)) return true;
  std::cerr << "meshwright: error: " << error << "\n";
  return false;
}

struct RenderArgs {
  std::string deck, format, view, size = "1024x768", field = "part", ids, out, reference, colormap,
      preset, criteria_file, select, json;
  std::string parts, to, against;  // part-distance (--parts --to), penetration (--parts --against)
  double min_depth = 0;
  std::vector<double> range;
  double threshold = std::numeric_limits<double>::quiet_NaN();
  double target_size = 0.0, crease = 15.0;
  std::string unit;  // --unit
  bool ortho = false, no_edges = false, glyphs = false, no_legend = false, paper_range = false;
  float lod_pixels = engine::DrawOptions{}.lod_pixels;
};

// One legend row as JSON: what the picture's key says, for scripts.
nlohmann::ordered_json legend_entry_json(const engine::LegendEntry& e) {
  nlohmann::ordered_json j;
  j["label"] = e.label;
  if (e.count >= 0) j["count"] = e.count;
  j["color"] = {e.color[0], e.color[1], e.color[2], e.color[3]};
  return j;
}

int run_render(const RenderArgs& a) {
  reserve_stdout_for_json(a.json);
  std::uint32_t w = 0, h = 0;
  if (std::string why; !parse_image_size(a.size, w, h, why)) {
    std::cerr << "meshwright: error: --size " << io::quote_excerpt(a.size, 40) << ": " << why << "\n";
    return kExitBadInput;
  }
  // No --view: the iso view, or a flat model's normal (shape_view_axes).
  const auto view = a.view.empty() ? std::optional<ViewPreset>() : parse_view_preset(a.view);
  if (!a.view.empty() && !view) {
    std::cerr << "meshwright: error: --view must be iso, front, top or side\n";
    return kExitBadInput;
  }
  const std::optional<fields::FieldName> field = fields::parse_field_name(a.field);
  if (!field) {
    std::cerr << "meshwright: error: --field must be " << fields::field_names_help() << ", got '" << a.field << "'\n";
    return kExitBadInput;
  }
  const bool needs_reference = fields::needs_reference(field->kind);
  const bool part_distance = field->kind == fields::FieldKind::kPartDistance;
  const bool penetration = field->kind == fields::FieldKind::kPenetration;
  if (part_distance && (a.parts.empty() || a.to.empty())) {
    std::cerr << "meshwright: error: --field part-distance needs --parts EXPR (whose nodes) and --to EXPR (the surface "
                 "of which parts), e.g. --parts \"part 3\" --to \"part 1\"\n";
    return kExitBadInput;
  }
  if (!a.parts.empty() && !part_distance && !penetration) {
    std::cerr << "meshwright: error: --parts is for --field part-distance or penetration\n";
    return kExitBadInput;
  }
  if (!a.to.empty() && !part_distance) {
    std::cerr << "meshwright: error: --to is for --field part-distance\n";
    return kExitBadInput;
  }
  if ((!a.against.empty() || a.min_depth != 0) && !penetration) {
    std::cerr << "meshwright: error: --against and --min-depth are for --field penetration\n";
    return kExitBadInput;
  }
  if (needs_reference && a.reference.empty()) {
    std::cerr << "meshwright: error: --field " << a.field << " needs --reference DECK (the deck before the edit)\n";
    return kExitBadInput;
  }
  if (!a.range.empty() && (a.range.size() != 2 || !std::isfinite(a.range[0]) || !std::isfinite(a.range[1]) ||
                           !(float(a.range[1]) > float(a.range[0])) || !std::isfinite(float(a.range[1]) - float(a.range[0])))) {
    std::cerr << "meshwright: error: --range needs two finite values A < B (apart in single precision)\n";
    return kExitBadInput;
  }
  std::optional<engine::ColorMap> cmap;
  if (!a.colormap.empty() && !(cmap = engine::parse_color_map(a.colormap))) {
    std::cerr << "meshwright: error: --colormap must be rainbow, viridis, coolwarm, gray or traffic\n";
    return kExitBadInput;
  }
  std::optional<quality::Criteria> criteria;
  if (a.glyphs || fields::needs_quality(field->kind)) {
    criteria = criteria_from_args(a.preset, a.criteria_file, a.target_size);
    if (!criteria) return kExitBadInput;
  }
  edit::DocumentOptions document_options;
  document_options.features.crease_angle_deg = a.crease;  // the emphasised feature lines
  std::optional<edit::Document> doc = open_document(a.deck, a.format, document_options);
  if (!doc) return kExitBadInput;
  print_warnings(doc->deck().warnings);
  const Model& model = doc->model();
  // The preset's lengths are in mm: scaled to the deck's unit (stated, inferred or --unit).
  quality::Criteria unused_criteria;
  const DeckUnits units =
      apply_units(model, a.unit, a.criteria_file.empty(), a.target_size, criteria ? *criteria : unused_criteria);
  std::cout << units_line(units, criteria ? criteria->defaults.target_size : 0.0) << "\n";
  std::optional<io::Deck> ref;
  if (needs_reference) {
    ref = load_deck(a.reference, "");
    if (!ref) return kExitBadInput;
  }
  // The pictures may not replace the decks read, devices or read-only files: said before rendering.
  const io::WritePolicy policy = output_policy({&doc->deck(), ref ? &*ref : nullptr}, {a.criteria_file});
  if (!distinct_outputs({{"-o", a.out}, {"--ids", a.ids}, {"--json", json_to_stdout(a.json) ? std::string() : a.json}}))
    return kExitBadInput;
  if (!editor::image_format_for(a.out)) {
    print_error(make_error(ErrorCode::kInvalidArgument, "unknown image extension; name the picture .png or .jpg", a.out));
    return kExitBadInput;
  }
  if (!a.ids.empty() && std::string(editor::image_format_for(a.ids) ? editor::image_format_for(a.ids) : "") != "png") {
    print_error(make_error(ErrorCode::kInvalidArgument, "the element-ID image is exact only as PNG; name it .png", a.ids));
    return kExitBadInput;
  }
  for (const std::string& target : {a.out, a.ids}) {
    if (target.empty()) continue;
    if (Result<std::filesystem::path> t = io::OutputBatch(policy).check_target(target); !t) {
      print_error(t.error());
      return kExitBadInput;
    }
  }

  std::vector<std::uint32_t> selected;
  if (!a.select.empty()) {
    auto mask = select::select_nodes(a.select, model);
    if (!mask) {
      Error e = mask.error();
      e.message = "--select: " + e.message;
      print_error(e);
      return kExitBadInput;
    }
    selected = select::mask_indices(*mask);
  }
  const Topology& topo = doc->topology();
  const features::Features& features = doc->features();
  const quality::QualityEvaluator no_quality;  // no criteria asked for: nothing judged
  const quality::QualityEvaluator& quality = criteria ? doc->quality(*criteria) : no_quality;

  fields::FieldInputs inputs{.model = &model, .quality = &quality, .criteria_name = criteria ? criteria->name : std::string(),
                             .reference = ref ? &ref->model : nullptr, .units = units};
  // Parts by selection expressions ("part 3", a title); for the penetration empty = all parts.
  for (const auto& [option, expr, out] : {std::tuple{"--parts", &a.parts, &inputs.from_parts},
                                          std::tuple{"--to", &a.to, &inputs.to_parts},
                                          std::tuple{"--against", &a.against, &inputs.penetration.against}}) {
    if (expr->empty()) continue;
    Result<std::vector<contact::PartIndex>> named = fields::parts_named(model, *expr);
    if (!named) {
      Error e = named.error();
      e.message = std::string(option) + " " + io::quote_excerpt(*expr, 60) + ": " + e.message;
      print_error(e);
      return kExitBadInput;
    }
    *out = std::move(*named);
  }
  inputs.to_name = io::quote_excerpt(a.to, 40);
  inputs.penetration.parts = inputs.from_parts;
  inputs.penetration.min_depth = a.min_depth;
  Result<fields::ScalarField> computed = fields::compute_field(*field, inputs);
  if (!computed) { print_error(computed.error()); return kExitBadInput; }
  fields::ScalarField& f = *computed;
  for (const std::string& warning : f.warnings) std::cerr << "warning: " << warning << "\n";
  if (!f.summary.empty()) std::cout << a.field << ": " << f.summary << "\n";
  fields::DisplayChoice choice;
  choice.paper_range = a.paper_range;
  if (!a.range.empty()) choice.range = {{float(a.range[0]), float(a.range[1])}};
  if (std::isfinite(a.threshold)) {
    if (!std::isfinite(float(a.threshold))) {  // the renderer holds it in single precision
      print_error(make_error(ErrorCode::kInvalidArgument, "--threshold is beyond single precision (|value| < 3.4e38)"));
      return kExitBadInput;
    }
    choice.threshold = float(a.threshold);
  }
  choice.map = cmap;
  fields::prepare_display(f, choice);

  auto ctx = engine::Context::create();
  if (!ctx) { print_error(ctx.error()); return kExitBadInput; }
  {
    VkPhysicalDeviceProperties props{};
    vkGetPhysicalDeviceProperties((*ctx)->physical_device(), &props);
    if (w > props.limits.maxImageDimension2D || h > props.limits.maxImageDimension2D) {
      std::cerr << "meshwright: error: --size " << w << "x" << h << ": " << (*ctx)->device_name() << " draws images of at most "
                << props.limits.maxImageDimension2D << " pixels a side\n";
      return kExitBadInput;
    }
  }
  auto pass = engine::create_scene_render_pass(**ctx);
  if (!pass) { print_error(pass.error()); return kExitBadInput; }
  int rc = kExitOk;
  {
    auto target = engine::OffscreenTarget::create(**ctx, *pass, w, h);
    auto renderer = target ? engine::Renderer::create(**ctx, *pass)
                           : Result<std::unique_ptr<engine::Renderer>>(target.error());
    Status s = renderer ? (*renderer)->update(model, topo, features.edge_bits) : Status(renderer.error());
    if (s && f.location != engine::FieldLocation::kNone) {
      s = (*renderer)->set_field(f.values);
      if (s) s = (*renderer)->set_color_map(f.map);
    }
    if (s && a.glyphs) s = (*renderer)->set_quality(quality.failed(), quality.warned(), quality.metrics().shape);
    if (s && !selected.empty()) s = (*renderer)->set_selected_nodes(selected);
    // The legend is laid out first, so the model is framed in the space it leaves; the view is
    // fitted to the nodes' projected bounds there.
    engine::Legend legend = fields::field_legend(f);
    if (f.location == engine::FieldLocation::kNone) legend.keys.push_back(engine::part_key(model));
    if (a.glyphs) legend.keys.push_back(engine::glyph_key(quality.failed(), quality.warned()));
    legend.keys.push_back(engine::edge_key(features.edge_bits, a.crease));
    const engine::LegendLayout legend_layout = a.no_legend ? engine::LegendLayout{} : engine::layout_legend(legend, w, h);
    const std::vector<glm::dvec3> frame_pts = framing_points(model);
    const PixelRect region = engine::model_region(legend_layout, w, h);
    glm::dvec3 forward, up;
    if (view) preset_axes(*view, forward, up);
    const Camera cam = view ? frame_points(frame_pts, forward, up, int(w), int(h), region, !a.ortho)
                            : frame_default_view(frame_pts, int(w), int(h), region, !a.ortho);
    engine::DrawOptions opt;
    opt.edges = !a.no_edges;
    opt.lod_pixels = a.lod_pixels;
    opt.glyphs = a.glyphs;
    opt.field = fields::field_display(f);
    if (s) s = (*renderer)->draw((*target)->view(), cam, opt);
    if (!s) { print_error(s.error()); rc = kExitBadInput; }
    if (rc == kExitOk) {
      auto rgba = (*target)->read_color();
      if (!rgba) { print_error(rgba.error()); rc = kExitBadInput; }
      else {
        if (!a.no_legend) engine::draw_legend(*rgba, w, h, legend);
        if (!write_png_atomic(a.out, w, h, *rgba, policy)) rc = kExitBadInput;
      }
    }
    if (rc == kExitOk && !a.ids.empty() && (*renderer)->lod_level(cam, w, h, opt) > 0) {
      // The level of detail's IDs are approximate: redraw the shells themselves for the ID image.
      if (Status e = (*renderer)->draw_exact((*target)->view(), cam, opt, 0, 0, w, h); !e) {
        print_error(e.error());
        rc = kExitBadInput;
      }
    }
    if (rc == kExitOk && !a.ids.empty()) {
      auto ids = (*target)->read_ids();
      if (!ids) { print_error(ids.error()); rc = kExitBadInput; }
      else {
        std::vector<std::uint8_t> bytes(ids->size() * 4);
        for (std::size_t i = 0; i < ids->size(); ++i)
          for (int b = 0; b < 4; ++b) bytes[4 * i + b] = std::uint8_t((*ids)[i] >> (8 * b));
        if (!write_png_atomic(a.ids, w, h, bytes, policy)) rc = kExitBadInput;
      }
    }
    if (rc == kExitOk) {
      std::cout << "rendered " << model.shells.size() << " shells, " << w << "x" << h << " on "
                << (*ctx)->device_name() << " -> " << a.out;
      if (a.glyphs) std::cout << " (" << (*renderer)->last_glyph_count() << " quality glyphs)";
      if (const OtherGeometry& g = (*renderer)->others().geometry(); g.solids + g.lines + g.points > 0)
        std::cout << "; also " << g.solids << " solids (" << g.face_nodes.size() << " boundary faces), " << g.lines
                  << " beams/springs, " << g.points << " masses/points" << (f.location != engine::FieldLocation::kNone ? " in grey (shell field)" : "");
      std::cout << "\n";
    }
    if (rc == kExitOk && !a.json.empty()) {
      nlohmann::ordered_json j;
      j["command"] = "render";
      j["deck"] = a.deck;
      j["output"] = a.out;
      if (!a.ids.empty()) j["ids"] = a.ids;
      j["width"] = w;
      j["height"] = h;
      j["device"] = (*ctx)->device_name();
      j["view"] = a.view.empty() ? "default (from the model's shape)" : a.view;
      j["units"] = units_json(units, criteria ? criteria->defaults.target_size : 0.0);
      j["field"] = a.field;
      if (f.location != engine::FieldLocation::kNone && legend.gradient) j["range"] = {f.lo, f.hi};
      if (!f.summary.empty()) j["summary"] = f.summary;
      j["shells"] = model.shells.size();
      if (a.glyphs) j["glyphs"] = (*renderer)->last_glyph_count();
      const OtherGeometry& g = (*renderer)->others().geometry();
      j["solids"] = g.solids;
      j["solid_boundary_faces"] = g.face_nodes.size();
      j["beams_springs"] = g.lines;
      j["masses_points"] = g.points;
      nlohmann::ordered_json lj;
      lj["title"] = legend.title;
      lj["classes"] = nlohmann::ordered_json::array();
      for (const engine::LegendEntry& e : legend.classes) lj["classes"].push_back(legend_entry_json(e));
      lj["keys"] = nlohmann::ordered_json::array();
      for (const engine::LegendKey& k : legend.keys) {
        nlohmann::ordered_json kj;
        kj["title"] = k.title;
        kj["entries"] = nlohmann::ordered_json::array();
        for (const engine::LegendEntry& e : k.entries) kj["entries"].push_back(legend_entry_json(e));
        lj["keys"].push_back(std::move(kj));
      }
      j["legend"] = std::move(lj);
      io::WritePolicy json_policy = policy;  // nor over the pictures just written
      for (const std::string& written : {a.out, a.ids})
        if (!written.empty())
          if (std::optional<io::FileId> id = io::file_id(written)) json_policy.inputs.push_back(*id);
      if (!emit_json(a.json, j, json_policy)) rc = kExitBadInput;
    }
  }
  vkDestroyRenderPass((*ctx)->device(), *pass, nullptr);
  return rc;
}

}  // namespace

Command add_render_command(CLI::App& root) {
  auto args = std::make_shared<RenderArgs>();
  Command c;
  c.app = root.add_subcommand("render", "Render a deck headless to a PNG (Vulkan, lavapipe without a GPU)");
  c.app->add_option("deck", args->deck, "Deck file")->required()->check(non_empty());
  c.app->add_option("--format", args->format, "Deck format (default: from the file)")->check(non_empty());
  c.app->add_option("--view", args->view,
                    "View preset: iso, front, top, side (default: iso, or a flat model seen from its normal, tilted "
                    "25 degrees)");
  c.app->add_option("--size", args->size,
                    "Image size WxH, each side 1.." + std::to_string(kMaxImageSide) + ", at most " +
                        std::to_string(kMaxImagePixels / (1024 * 1024)) + " Mpixel")
      ->default_val("1024x768");
  c.app->add_option("--field", args->field,
                    "Colouring: part, quality, thickness, distance, displacement, part-distance (signed, of --parts "
                    "to --to, coolwarm), penetration (depth per node, perforations striped), or a quality metric "
                    "(warpage, aspect_ratio, min_angle, ...)")
      ->default_val("part");
  c.app->add_option("--parts", args->parts,
                    "For --field part-distance: whose nodes are measured; for penetration: whose nodes and edges are "
                    "checked (default all). A selection expression naming whole parts, e.g. \"part 3\"")
      ->check(non_empty());
  c.app->add_option("--to", args->to, "For --field part-distance: the parts whose surface is measured to (expression)")
      ->check(non_empty());
  c.app->add_option("--against", args->against,
                    "For --field penetration: the parts checked against (expression; default all)")
      ->check(non_empty());
  c.app->add_option("--min-depth", args->min_depth,
                    "For --field penetration: only depths above this, deck length unit (default 0)")
      ->check(finite_in(0.0, std::numeric_limits<double>::max()));
  c.app->add_option("--reference", args->reference, "Deck before the edit, for --field distance|displacement")
      ->check(non_empty());
  c.app->add_flag("--paper-range", args->paper_range,
                  "For --field distance: the paper's display, values below 0.05 transparent and 0.05 .. 1 mapped "
                  "(deck length unit: mm for crash decks)");
  c.app->add_option("--range", args->range, "Field range A B mapped onto the colour map (default: the values' range)")
      ->expected(2)
      ->check(finite_number());
  c.app->add_option("--threshold", args->threshold, "Field values below this are not drawn (transparent)")
      ->check(finite_number());
  c.app->add_option("--colormap", args->colormap, "rainbow, viridis, coolwarm, gray, traffic")->check(non_empty());
  c.app->add_flag("--glyphs", args->glyphs, "Quality glyphs (red failure, yellow warning)");
  c.app->add_option("--select", args->select, "Show these nodes as white octahedra, e.g. \"1000-1500, part 3\"")
      ->check(non_empty());
  auto* preset = c.app->add_option("--preset", args->preset, "Criteria for glyphs and --field quality: crash (default)")
                     ->check(non_empty());
  c.app->add_option("--criteria", args->criteria_file, "Criteria file (JSON) instead of a preset")
      ->check(CLI::ExistingFile)
      ->excludes(preset);
  c.app->add_option("--target-size", args->target_size, "Target element size for the criteria, in the deck's length unit (default 5 mm in that unit)")
      ->check(finite_positive());
  add_unit_option(c.app, args->unit);
  c.app->add_option("--crease", args->crease, "Crease angle for the emphasised feature lines, degrees")
      ->default_val(15.0)
      ->check(finite_in(0.0, 180.0));
  c.app->add_option("--ids", args->ids, "Also write the element-ID image (index+1, RGBA little-endian PNG)")
      ->check(non_empty());
  c.app->add_flag("--ortho", args->ortho, "Orthographic projection (default perspective)");
  c.app->add_flag("--no-edges", args->no_edges, "No element-edge wireframe");
  c.app->add_flag("--no-legend", args->no_legend,
                  "No legend (colour bar or swatches with counts, part, glyph and edge keys); the model then fills the "
                  "whole picture");
  c.app->add_option("--lod-pixels", args->lod_pixels,
                    "Level of detail: where shells are smaller on screen, draw cell clusters of at most this many "
                    "pixels (0: every shell; default 4)")
      ->check(finite_in(0.0, 64.0));
  c.app->add_option("-o,--output", args->out, "Output picture: .png, or .jpg for JPEG")->required()->check(non_empty());
  add_json_option(c.app, args->json, "what was drawn (size, view, unit, field range, legend rows with counts)");
  add_input_options(c.app);
  add_output_options(c.app);
  c.run = [args] { return run_render(*args); };
  return c;
}

}  // namespace mw::cli
