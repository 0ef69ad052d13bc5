// The worker thread and its jobs. See worker.h.
#include "editor/app/worker.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <utility>
#include <vector>

#include "core/quality/evaluator.h"

namespace mw::editor {

void JobContext::set_progress(double fraction, std::string text) {
  const double f = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  std::lock_guard<std::mutex> lock(mutex_);
  fraction_ = f;
  if (!text.empty()) text_ = std::move(text);
}

relax::RelaxControl JobContext::relax_control(int max_iterations, double tolerance) {
  struct State {
    double first_move = 0;
  };
  auto state = std::make_shared<State>();
  relax::RelaxControl c;
  c.cancel = &cancel_;
  c.progress = [this, state, max_iterations, tolerance](int iteration, double max_move) {
    double f = max_iterations > 0 ? double(iteration) / max_iterations : 0.0;
    if (state->first_move <= 0 && max_move > 0) state->first_move = max_move;
    // The full method's largest move shrinks about geometrically toward the tolerance.
    if (state->first_move > tolerance && max_move > 0 && tolerance > 0)
      f = std::max(f, std::log(state->first_move / std::max(max_move, tolerance)) / std::log(state->first_move / tolerance));
    char buf[160];
    std::snprintf(buf, sizeof buf, "iteration %d, largest move %.3g", iteration, max_move);  // the job's name says what
    set_progress(0.95 * f, buf);  // the rest: polish, guard and the edit
  };
  return c;
}

Worker::~Worker() {
  cancel();
  join();
}

void Worker::join() {
  if (thread_.joinable()) thread_.join();
}

bool Worker::start(std::string name, Function job, Finished finished, bool reads_document) {
  if (busy()) return false;
  join();  // a finished thread whose outcome poll() took
  context_ = std::make_unique<JobContext>();
  name_ = std::move(name);
  reads_document_ = reads_document;
  finished_ = std::move(finished);
  started_ = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = false;
    outcome_.reset();
  }
  busy_.store(true, std::memory_order_release);
  JobContext* ctx = context_.get();
  thread_ = std::thread([this, ctx, job = std::move(job)] {
    JobOutcome o;
    try {
      o = job(*ctx);
    } catch (const std::exception& e) {  // out of memory, say: reported, never a crash
      o = JobOutcome{};
      o.state = JobOutcome::State::kFailed;
      o.message = std::string("internal error: ") + e.what();
    }
    // A job that finished although asked to stop is dropped all the same: the user said no.
    if (ctx->cancelled() && o.state == JobOutcome::State::kDone) {
      o.state = JobOutcome::State::kCancelled;
      o.message = name_ + " cancelled: nothing was changed";
    }
    if (o.state != JobOutcome::State::kDone) o.edit.reset();
    std::lock_guard<std::mutex> lock(mutex_);
    outcome_ = std::move(o);
    done_ = true;
    done_cv_.notify_all();
  });
  return true;
}

void Worker::cancel() {
  if (busy() && context_) context_->cancel_.store(true, std::memory_order_relaxed);
}

std::optional<JobProgress> Worker::progress() const {
  if (!busy() || !context_) return std::nullopt;
  JobProgress p;
  p.name = name_;
  {
    std::lock_guard<std::mutex> lock(context_->mutex_);
    p.fraction = context_->fraction_;
    p.text = context_->text_;
  }
  p.cancelling = context_->cancelled();
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  return p;
}

void Worker::wait() const {
  if (!busy()) return;
  std::unique_lock<std::mutex> lock(mutex_);
  done_cv_.wait(lock, [this] { return done_; });
}

std::optional<JobOutcome> Worker::poll(edit::Document* doc) {
  if (!busy()) return std::nullopt;
  std::optional<JobOutcome> o;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!done_) return std::nullopt;
    o = std::move(outcome_);
    outcome_.reset();
    done_ = false;
  }
  join();
  // Cancelled after it finished but before its edit was applied: dropped all the same.
  if (context_->cancelled() && o->state == JobOutcome::State::kDone) {
    o->state = JobOutcome::State::kCancelled;
    o->message = name_ + " cancelled: nothing was changed";
    o->edit.reset();
  }
  if (o->state == JobOutcome::State::kDone && o->edit) {
    if (!doc) {
      o->apply_error = "no document to apply the result to";
    } else if (!o->edit->empty()) {
      // Validated against the document as it is: had anything changed it since the job
      // started, the old positions would differ and nothing would be applied.
      Result<edit::ApplyReport> r = doc->apply_step(std::move(*o->edit));
      if (r) o->applied = true;
      else o->apply_error = r.error().to_string();
      if (r && !r->message.empty()) o->message += "\n" + r->message;
    }
    o->edit.reset();
  }
  Finished finished = std::move(finished_);
  finished_ = {};
  busy_.store(false, std::memory_order_release);  // `finished` may start the next job
  if (finished) finished(*o);
  return o;
}

namespace {

bool same_features(const features::FeatureParams& a, const features::FeatureParams& b) {
  return a.crease_angle_deg == b.crease_angle_deg && a.in_line_turn_deg == b.in_line_turn_deg &&
         a.corner_angle_deg == b.corner_angle_deg && a.part_borders == b.part_borders &&
         a.fix_other_element_nodes == b.fix_other_element_nodes;
}

}  // namespace

Worker::Function relax_job(edit::Document& doc, const relax::RelaxParams& params_in) {
  // Everything relax_edit would build, built now on the UI thread (core/edit/relax_operation.cpp).
  const Topology& topo = doc.topology();
  relax::PreparedSurface prepared;
  if (doc.options().keep_original_surface && same_features(params_in.features, doc.feature_params())) {
    prepared.features = &doc.features();
    prepared.surface = &doc.original_surface();
  }
  auto movable = std::make_shared<std::vector<std::uint8_t>>(params_in.movable.begin(), params_in.movable.end());
  // The criteria are copied too: the caller's (the quality panel's) may change while the job runs.
  std::shared_ptr<const quality::Criteria> criteria;
  if (params_in.criteria) criteria = std::make_shared<const quality::Criteria>(*params_in.criteria);
  const edit::Document* d = &doc;
  return [d, &topo, prepared, movable, criteria, params = params_in](JobContext& ctx) mutable {
    params.movable = *movable;
    params.criteria = criteria.get();
    const char* what = params.method == relax::Method::kHierarchical ? "hierarchical relaxation" : "relaxation";
    JobOutcome o;
    const relax::RelaxControl control = ctx.relax_control(params.max_iterations, params.tolerance);
    Result<relax::RelaxResult> r = relax::relax(d->model(), topo, params, control, prepared);
    if (!r) {
      o.state = JobOutcome::State::kFailed;
      o.message = r.error().to_string();
      return o;
    }
    o.result = r->stats;
    if (r->stats.cancelled || ctx.cancelled()) {
      o.state = JobOutcome::State::kCancelled;
      o.message = std::string(what) + " cancelled after " + std::to_string(r->stats.iterations) +
                  " iterations: the model is unchanged";
      return o;
    }
    ctx.set_progress(0.97, "building the edit");
    std::vector<NodeIndex> nodes;
    nodes.reserve(r->nodes.size());
    for (std::uint32_t i : r->nodes) nodes.push_back(NodeIndex(i));
    Result<edit::Edit> e = edit::move_nodes_edit(*d, nodes, r->x, r->y, r->z, "relax");
    if (!e) {
      o.state = JobOutcome::State::kFailed;
      o.message = e.error().to_string();
      return o;
    }
    o.message = std::string(what) + ": " + std::to_string(nodes.size()) + " nodes moved, " +
                std::to_string(r->stats.iterations) + " iterations, " +
                std::to_string(r->stats.inversions_prevented) + " folding steps refused";
    o.edit = std::move(*e);
    ctx.set_progress(1.0, "done");
    return o;
  };
}

Worker::Function load_job(std::string path) {
  return [path = std::move(path)](JobContext& ctx) {
    ctx.set_progress(0.0, "reading " + path);
    JobOutcome o;
    Result<edit::Document> d = edit::Document::open(path);
    if (!d) {
      o.state = JobOutcome::State::kFailed;
      o.message = d.error().to_string();
      return o;
    }
    o.message = "opened " + path;
    o.result = std::make_shared<edit::Document>(std::move(*d));
    ctx.set_progress(1.0, "read");
    return o;
  };
}

Worker::Function check_job(const Model& model, const Topology& topology, quality::Criteria criteria) {
  const Model* m = &model;
  const Topology* t = &topology;
  return [m, t, criteria = std::move(criteria)](JobContext& ctx) {
    JobOutcome o;
    ctx.set_progress(0.0, "evaluating " + std::to_string(m->shells.size()) + " shells");
    auto q = std::make_shared<quality::QualityEvaluator>();
    q->evaluate(*m, *t, criteria);
    o.message = "checked: " + std::to_string(q->total().failed) + " shells failed, " +
                std::to_string(q->total().warned) + " warned";
    o.result = std::move(q);
    ctx.set_progress(1.0, "done");
    return o;
  };
}

}  // namespace mw::editor
