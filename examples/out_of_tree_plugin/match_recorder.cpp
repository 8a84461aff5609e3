#include "match_recorder.h"

#include <roadwork/json.h>

namespace acme {

using roadwork::Status;

void MatchRecorder::contract(roadwork::Contract& c) {
  c.input<roadwork::Matches>("MATCHES").describe("matched objects; their contours travel with them");
  c.input<roadwork::Odometry>("ODOM").sample().optional_port().describe("the vehicle's pose and speed");
  c.option_string("file", "matches.jsonl").describe("JSON lines file in the run's output folder");
  // An output node that declares no queue blocks rather than drops in --realtime mode.
}

Status MatchRecorder::open(roadwork::OpenContext& ctx) {
  return out_.open(ctx.output_path(ctx.options().get_string("file")));
}

Status MatchRecorder::process(roadwork::Context& ctx) {
  const auto* matches = ctx.get<roadwork::Matches>("MATCHES");
  if (matches->items.empty()) return Status::ok();
  nlohmann::json line = {{"t", roadwork::to_seconds(ctx.timestamp())}, {"matches", *matches}};
  if (const auto* odom = ctx.get<roadwork::Odometry>("ODOM")) line["odom"] = *odom;
  return out_.write_line(line.dump());  // one whole line per frame, kept if the run is killed
}

Status MatchRecorder::close(roadwork::Context& ctx) {
  ctx.log(roadwork::LogLevel::kInfo, std::to_string(out_.lines()) + " frames recorded in " + out_.path());
  return out_.close();
}

}  // namespace acme
