#include "chute/contact_law.hpp"

#include "chute/errors.hpp"

namespace chute {

std::string to_string(ContactLaw law) {
  switch (law) {
    case ContactLaw::linear:
      return "linear";
    case ContactLaw::hertz:
      break;
  }
  return "hertz";
}

ContactLaw parse_contact_law(const std::string& name) {
  if (name == "hertz") return ContactLaw::hertz;
  if (name == "linear") return ContactLaw::linear;
  throw InputError("law", "unknown contact law '" + name + "' (expected hertz or linear)");
}

}  // namespace chute
