// Subject identifiers (issue 12; session_log.h, SessionRecord::subject): the
// identifier a person is known by is stored as "hmac-sha256:HEX", HMAC-SHA256
// under a salt that stays on the machine, unless asked to keep it as given
// ("id:TEXT"). `catra screen --subject` and `catra export` share this.
#pragma once

#include <string>

#include "engine/base/error.h"

namespace catra {

// The salt: the text of `file`, else of the per-user salt file
// ($XDG_CONFIG_HOME or ~/.config)/catra/subject-salt, made from 32 random
// bytes the first time (only when `make_if_missing`: `catra export` must
// hash with the salt the other sessions were hashed with, never a new one).
// Sessions hashed with one salt group together; without the salt a hash
// cannot be checked against a guessed name.
Result<std::string> subject_salt(const std::string& file, bool make_if_missing = true);

// "hmac-sha256:" + HMAC-SHA256(salt, id) in lower-case hex.
std::string hashed_subject(const std::string& salt, const std::string& id);

}  // namespace catra
