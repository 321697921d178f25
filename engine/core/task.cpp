#include "engine/core/task.h"

namespace catra {

const char* task_name(Task task) {
  switch (task) {
    case Task::kPupil: return "pupil";
    case Task::kScan: return "scan";
    case Task::kBrightness: return "brightness";
    case Task::kContrast: return "contrast";
    case Task::kPsf: return "psf";
  }
  return "?";
}

std::optional<Task> task_from_name(const std::string& name) {
  for (Task t : kAllTasks) {
    if (name == task_name(t)) return t;
  }
  return std::nullopt;
}

}  // namespace catra
