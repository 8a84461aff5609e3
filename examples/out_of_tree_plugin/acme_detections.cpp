// ACME's detection tools for roadwork graphs: replay, filter and write detections.
// The plugin entry point lives in plugin_entry.cpp, so these nodes also link into unit tests.
#include "acme_detections.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace acme {

using roadwork::Context;
using roadwork::Contract;
using roadwork::Detections;
using roadwork::OpenContext;
using roadwork::Status;

void DetectionCsvSource::contract(Contract& c) {
  c.source();
  c.output<Detections>("DETECTIONS").describe("one packet per time stamp in the file");
  c.option_path("file").mandatory().existing().describe("CSV: t_s,class,score,x0,y0,x1,y1");
}

Status DetectionCsvSource::open(OpenContext& ctx) {
  const std::string path = ctx.options().get_path("file");
  std::ifstream in(path);
  if (!in) return Status::not_found("cannot read " + path);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::istringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    double v[6];
    bool ok = f.size() == 7;
    for (int k = 0; ok && k < 6; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(f[k == 0 ? 0 : k + 1].c_str(), &end);
      ok = end && *end == '\0' && end != f[k == 0 ? 0 : k + 1].c_str();
    }
    if (!ok) return Status::invalid(path + ":" + std::to_string(line_no) + ": expected t_s,class,score,x0,y0,x1,y1");
    const double t = v[0], score = v[1], x0 = v[2], y0 = v[3], x1 = v[4], y1 = v[5];
    const std::string& cls = f[1];
    Row r;
    r.t = roadwork::from_seconds(t);
    r.d.class_id = roadwork::class_from_name(cls);
    if (r.d.class_id < 0) return Status::invalid(path + ":" + std::to_string(line_no) + ": unknown class '" + cls + "'");
    r.d.label = cls;
    r.d.score = static_cast<float>(score);
    r.d.box = roadwork::Box{x0, y0, x1, y1};
    if (!rows_.empty() && r.t < rows_.back().t)
      return Status::invalid(path + ":" + std::to_string(line_no) + ": lines must be sorted by time");
    rows_.push_back(r);
  }
  return Status::ok();
}

Status DetectionCsvSource::process(Context& ctx) {
  if (next_ >= rows_.size()) {
    ctx.finish();
    return Status::ok();
  }
  Detections out;
  const roadwork::Timestamp t = rows_[next_].t;
  out.image_stamp = t;
  while (next_ < rows_.size() && rows_[next_].t == t) out.items.push_back(rows_[next_++].d);
  ctx.emit("DETECTIONS", t, std::move(out));
  return Status::ok();
}

void ScoreFilter::contract(Contract& c) {
  c.input<Detections>("IN");
  c.output<Detections>("OUT").describe("the detections that pass");
  c.option_doubles("min_score", {0.75, 0.7, 0.7, 0.7})
      .range(0, 1)
      .describe("per class: barrier, traffic_cone, panel_pass_left, panel_pass_right");
}

Status ScoreFilter::open(OpenContext& ctx) {
  min_score_ = ctx.options().get_doubles("min_score");
  if (min_score_.size() != roadwork::kNumClasses)
    return Status::invalid("min_score needs one value per class (" + std::to_string(roadwork::kNumClasses) + ")");
  return Status::ok();
}

Status ScoreFilter::process(Context& ctx) {
  const Detections* in = ctx.get<Detections>("IN");
  Detections out = *in;
  out.items.clear();
  for (const auto& d : in->items)
    if (d.class_id >= 0 && d.class_id < roadwork::kNumClasses && d.score >= min_score_[d.class_id]) out.items.push_back(d);
  ctx.emit("OUT", ctx.timestamp(), std::move(out));
  return Status::ok();
}

void DetectionCsvWriter::contract(Contract& c) {
  c.input<Detections>("IN");
  c.option_string("file", "detections.csv").describe("output file in the run's output folder");
}

Status DetectionCsvWriter::open(OpenContext& ctx) {
  ROADWORK_RETURN_IF_ERROR(out_.open(ctx.output_path(ctx.options().get_string("file"))));
  return out_.write_line("t_s,class,score,x0,y0,x1,y1");
}

Status DetectionCsvWriter::process(Context& ctx) {
  for (const auto& d : ctx.get<Detections>("IN")->items) {
    std::ostringstream row;
    row << roadwork::to_seconds(ctx.timestamp()) << ',' << d.label << ',' << d.score << ',' << d.box.x0 << ','
        << d.box.y0 << ',' << d.box.x1 << ',' << d.box.y1;
    ROADWORK_RETURN_IF_ERROR(out_.write_line(row.str()));
  }
  return Status::ok();
}

Status DetectionCsvWriter::close(Context&) { return out_.close(); }

}  // namespace acme
