// output.summary: per-frame text (roadworks present? how many, length, depth) and a final block.
#include <fstream>
#include <memory>

#include <roadwork/plugin.h>

#include <roadwork/output_file.h>
#include "summary_text.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Roadworks;
using roadwork::Status;

class SummaryOutput : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<Roadworks>("ACTIVE").describe("roadworks being built, one packet per frame");
    c.input<Roadworks>("FINISHED").trigger().optional_port().describe("roadworks as they finish");
    c.option_string("file", "summary.txt").describe("output file, relative to the run's output folder");
    c.option_bool("every_frame", true)
        .describe("a line for every frame; false: only for frames where the roadworks changed");
    c.queue(64, roadwork::DropPolicy::kBlock);
  }

  Status open(OpenContext& ctx) override {
    path_ = ctx.output_path(ctx.options().get_string("file"));
    // Streamed under a visible temporary name and renamed at close: summary.txt only ever exists
    // complete, while a crashed run leaves summary.txt.part with the frames up to the crash.
    part_path_ = path_ + ".part";
    every_frame_ = ctx.options().get_bool("every_frame");
    finished_wired_ = ctx.connected("FINISHED");
    tally_ = roadwork::outputs::SummaryTally(!finished_wired_);
    out_.open(part_path_, std::ios::out | std::ios::trunc);
    if (!out_) return Status::not_found("cannot write " + part_path_);
    return Status::ok();
  }

  Status process(Context& ctx) override {
    if (ctx.fired("FINISHED")) {
      const auto* finished = ctx.get<Roadworks>("FINISHED");
      if (!finished) return Status::precondition("no ROADWORKS packet", "FINISHED");
      for (const auto& rw : finished->sites)
        if (tally_.finished(rw)) ctx.log(roadwork::LogLevel::kInfo, roadwork::outputs::finished_notice(rw));
    }
    if (ctx.fired("ACTIVE")) {
      const auto* active = ctx.get<Roadworks>("ACTIVE");
      if (!active) return Status::precondition("no ROADWORKS packet", "ACTIVE");
      tally_.frame(*active);
      const std::string brief = roadwork::outputs::roadworks_brief(*active);
      if (every_frame_ || brief != last_brief_) {
        out_ << roadwork::outputs::frame_line(ctx.timestamp(), *active) << '\n';
        out_.flush();
        if (!out_) return Status::internal("write failed: " + part_path_);
      }
      last_brief_ = brief;
    }
    return Status::ok();
  }

  Status close(Context& ctx) override {
    if (!out_.is_open()) return Status::ok();
    const std::string block = tally_.final_block();
    out_ << block;
    out_.close();
    if (!out_) return Status::internal("write failed: " + part_path_);
    ctx.log(roadwork::LogLevel::kInfo, block.substr(0, block.find('\n')));
    return roadwork::rename_durably(part_path_, path_);
  }

 private:
  std::string path_, part_path_, last_brief_ = "\x01";
  bool every_frame_ = true, finished_wired_ = false;
  roadwork::outputs::SummaryTally tally_;
  std::ofstream out_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_output_summary", "1.0.0",
                roadwork::node_type<SummaryOutput>("output.summary", roadwork::kind::kOutput,
                                                   "Textual summary: roadworks per frame, length and depth"))
