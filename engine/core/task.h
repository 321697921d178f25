// The five tasks a person can be asked (eye-model.md section 6).
#pragma once

#include <array>
#include <optional>
#include <string>

namespace catra {

enum class Task { kPupil, kScan, kBrightness, kContrast, kPsf };

inline constexpr std::array<Task, 5> kAllTasks = {Task::kPupil, Task::kScan, Task::kBrightness,
                                                  Task::kContrast, Task::kPsf};

// "pupil", "scan", "brightness", "contrast", "psf": the names used in
// maps.json's `responses` and in the session log.
const char* task_name(Task task);
std::optional<Task> task_from_name(const std::string& name);

}  // namespace catra
