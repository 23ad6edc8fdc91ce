#pragma once
// A scene that cannot be run. field() is the Scene field's path as written
// in a scene file ("contact.mu", "profile.window"), or "" for a file that
// cannot be read or parsed. It is a std::invalid_argument and knows nothing
// of the engine, so that the client can read scene files without it; the
// conversion to the engine's structs (chute_scenefile) turns every refusal
// of the engine into one of these, renamed to the Scene's field.
#include <stdexcept>
#include <string>

namespace chute::scenefile {

class SceneError : public std::invalid_argument {
 public:
  // `source` names where the scene came from (a file, a request) for what().
  SceneError(std::string field, std::string reason, std::string source = "")
      : std::invalid_argument(message(source, field, reason)),
        field_(std::move(field)),
        reason_(std::move(reason)),
        source_(std::move(source)) {}

  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }
  const std::string& source() const { return source_; }

 private:
  static std::string message(const std::string& source, const std::string& field, const std::string& reason) {
    return (source.empty() ? "" : source + ": ") + (field.empty() ? "" : field + ": ") + reason;
  }
  std::string field_, reason_, source_;
};

}  // namespace chute::scenefile
