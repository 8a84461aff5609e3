// Status values: how nodes and the runtime report errors. Nothing is thrown across the plugin
// boundary; a node returns a Status and the runtime adds the node name where it is missing.
#pragma once

#include <string>
#include <utility>

namespace roadwork {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,   // bad option value, malformed input packet
  kNotFound,          // missing file, missing model, unknown name
  kFailedPrecondition,// required input absent, called in the wrong state
  kOutOfRange,        // value outside what the node can handle (wrong image size, ...)
  kInternal,          // bug or unexpected exception
  kUnavailable,       // device/sensor not reachable
  kCancelled,         // stopped on request (Ctrl-C)
};

class Status {
 public:
  Status() = default;
  static Status ok() { return Status(); }
  static Status error(StatusCode code, std::string message, std::string port = {}) {
    Status s;
    s.code_ = code;
    s.message_ = std::move(message);
    s.port_ = std::move(port);
    return s;
  }
  static Status invalid(std::string message, std::string port = {}) {
    return error(StatusCode::kInvalidArgument, std::move(message), std::move(port));
  }
  static Status not_found(std::string message, std::string port = {}) {
    return error(StatusCode::kNotFound, std::move(message), std::move(port));
  }
  static Status precondition(std::string message, std::string port = {}) {
    return error(StatusCode::kFailedPrecondition, std::move(message), std::move(port));
  }
  static Status out_of_range(std::string message, std::string port = {}) {
    return error(StatusCode::kOutOfRange, std::move(message), std::move(port));
  }
  static Status internal(std::string message, std::string port = {}) {
    return error(StatusCode::kInternal, std::move(message), std::move(port));
  }

  bool is_ok() const { return code_ == StatusCode::kOk; }
  explicit operator bool() const { return is_ok(); }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  const std::string& port() const { return port_; }
  const std::string& node() const { return node_; }

  // The runtime fills in the node name; a node may set it for errors it forwards.
  Status& with_node(std::string node) {
    if (node_.empty()) node_ = std::move(node);
    return *this;
  }
  Status& with_port(std::string port) {
    if (port_.empty()) port_ = std::move(port);
    return *this;
  }

  // "node 'matcher' port 'DETECTIONS': message"
  std::string to_string() const {
    if (is_ok()) return "ok";
    std::string out;
    if (!node_.empty()) out += "node '" + node_ + "'";
    if (!port_.empty()) out += (out.empty() ? "" : " ") + std::string("port '") + port_ + "'";
    if (!out.empty()) out += ": ";
    out += message_;
    return out;
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  std::string port_;
  std::string node_;
};

// Early-return helper for functions that return Status.
#define ROADWORK_RETURN_IF_ERROR(expr)          \
  do {                                          \
    ::roadwork::Status _rw_status = (expr);     \
    if (!_rw_status.is_ok()) return _rw_status; \
  } while (0)

}  // namespace roadwork
