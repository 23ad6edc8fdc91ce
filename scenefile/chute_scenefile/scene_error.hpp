#pragma once
// A scene that cannot be run. It is an InputError, so whatever already maps
// bad input to an exit status or an error reply handles it; field() is the
// Scene field's path as written in a scene file ("contact.mu",
// "profile.window"), or "" for a file that cannot be read or parsed.
#include <string>

#include "chute/errors.hpp"

namespace chute::scenefile {

class SceneError : public InputError {
 public:
  // `source` names where the scene came from (a file, a request) for what().
  SceneError(std::string field, std::string reason, std::string source = "")
      : InputError(field, reason),
        reason_(std::move(reason)),
        source_(std::move(source)),
        message_((source_.empty() ? "" : source_ + ": ") + (field.empty() ? "" : field + ": ") + reason_) {}

  const char* what() const noexcept override { return message_.c_str(); }
  const std::string& reason() const { return reason_; }
  const std::string& source() const { return source_; }

 private:
  std::string reason_, source_, message_;
};

}  // namespace chute::scenefile
