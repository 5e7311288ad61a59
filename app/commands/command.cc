#include "app/commands/command.h"

#include <ostream>

#include "core/util/error.h"

namespace skeltrack {

int RunGuarded(const std::string& command, std::ostream& err,
               const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    err << "skeltrack " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "skeltrack " << command << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace skeltrack
