// The unit of computation.
//
// Lifecycle, driven by the runtime:
//   static void contract(Contract&)   what the type offers (ports, options); no instance needed
//   open(OpenContext&)                validated options in hand; load models, open files
//   process(Context&)                 once per firing (see InputPolicy) or, for sources, per poll
//   close(Context&)                   end of stream or stop request; may still emit (flush)
//
// Every method returns a Status; nothing may be thrown out of a node (the export macro in
// plugin.h wraps each call so a stray exception becomes an internal error naming the node).
// Contexts are interfaces implemented by the runtime: a plugin links nothing of the core.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "roadwork/contract.h"
#include "roadwork/options.h"
#include "roadwork/packet.h"
#include "roadwork/status.h"

namespace roadwork {

enum class LogLevel { kDebug, kInfo, kWarning, kError };

// Services available to a node at open().
class OpenContext {
 public:
  virtual ~OpenContext() = default;
  virtual std::string_view node_name() const = 0;
  virtual const Options& options() const = 0;
  // The run's output folder (`roadwork run --out DIR`); created by the runtime. `file` is
  // returned joined to it; absolute `file` is returned as is.
  virtual std::string output_path(std::string_view file) const = 0;
  // Whether an output or input port of this instance is wired in the graph.
  virtual bool connected(std::string_view port) const = 0;
  virtual void log(LogLevel level, std::string_view message) = 0;
};

// Services available to a node in process() and close().
class Context {
 public:
  virtual ~Context() = default;
  virtual std::string_view node_name() const = 0;

  // Timestamp of the firing: the packet(s) that made the node run. For sources, the timestamp of
  // the last packet they emitted (0 before the first).
  virtual Timestamp timestamp() const = 0;

  // The packet on `port` for this firing: a sync/trigger input's packet, or a sample input's
  // latest value. nullptr when the port has none (unconnected, not yet received, or another
  // trigger input fired).
  virtual const Packet* input(std::string_view port) const = 0;
  // True when `port` is one of the inputs that made the node fire.
  virtual bool fired(std::string_view port) const = 0;

  template <class T>
  const T* get(std::string_view port) const {
    const Packet* p = input(port);
    return p ? p->get<T>() : nullptr;
  }
  template <class T>
  std::shared_ptr<const T> share(std::string_view port) const {
    const Packet* p = input(port);
    return p ? p->share<T>() : nullptr;
  }

  // Sends a packet on an output port. Timestamps on one port must not decrease. Emitting on an
  // unconnected port is allowed and costs nothing.
  virtual void emit(std::string_view port, Packet packet) = 0;
  template <class T>
  void emit(std::string_view port, Timestamp t, T value) {
    emit(port, Packet::make<T>(t, std::move(value)));
  }

  virtual bool connected(std::string_view port) const = 0;

  // Sources: no more packets will follow. The runtime stops polling this node.
  virtual void finish() = 0;
  // True once the run is asked to stop (Ctrl-C, error elsewhere). Long loops should check it.
  virtual bool stop_requested() const = 0;

  virtual std::string output_path(std::string_view file) const = 0;
  virtual void log(LogLevel level, std::string_view message) = 0;
};

class Node {
 public:
  virtual ~Node() = default;
  virtual Status open(OpenContext& ctx) { (void)ctx; return Status::ok(); }
  virtual Status process(Context& ctx) = 0;
  virtual Status close(Context& ctx) { (void)ctx; return Status::ok(); }
};

}  // namespace roadwork
