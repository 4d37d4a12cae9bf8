// kiln/core/log.h — one place where warnings and messages go.
//
// Libraries call kiln::log::warn(...) and friends; the application decides where lines end up by
// installing a sink (the `kiln` CLI prints "kiln: warning: ..." on stderr and honours --quiet).
// Without a sink, warnings and errors go to stderr and info/debug lines are dropped. Thread-safe.
#pragma once

#include <functional>
#include <iostream>
#include <mutex>
#include <string_view>
#include <utility>

namespace kiln::log {

enum class Level { debug, info, warning, error };

constexpr std::string_view to_string(Level level) {
  switch (level) {
    case Level::debug: return "debug";
    case Level::info: return "info";
    case Level::warning: return "warning";
    case Level::error: return "error";
  }
  return "?";
}

using Sink = std::function<void(Level, std::string_view)>;

namespace detail {
struct State {
  std::mutex mutex;
  Sink sink;
};
inline State& state() {
  static State s;
  return s;
}
}  // namespace detail

// Installs the sink that receives every line; an empty sink restores the default.
inline void set_sink(Sink sink) {
  auto& s = detail::state();
  std::lock_guard lock(s.mutex);
  s.sink = std::move(sink);
}

inline void write(Level level, std::string_view message) {
  auto& s = detail::state();
  std::lock_guard lock(s.mutex);
  if (s.sink) {
    s.sink(level, message);
  } else if (level >= Level::warning) {
    std::cerr << "kiln: " << to_string(level) << ": " << message << '\n';
  }
}

inline void debug(std::string_view message) { write(Level::debug, message); }
inline void info(std::string_view message) { write(Level::info, message); }
inline void warn(std::string_view message) { write(Level::warning, message); }
inline void error(std::string_view message) { write(Level::error, message); }

}  // namespace kiln::log
