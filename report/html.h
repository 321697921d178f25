// What an HTML page made by catra needs that HTML itself does not give:
// text escaped for it, and files inlined as data: URIs (base64, RFC 4648 via
// OpenSSL), so that a report is one file that opens with no network.
#pragma once

#include <string>
#include <string_view>

#include "engine/base/error.h"

namespace catra::report {

// `&`, `<`, `>`, `"` and `'` as character references.
std::string escape(std::string_view text);
// "data:MIME;base64,..." of these bytes.
std::string data_uri(std::string_view mime, std::string_view bytes);
// One number through a printf format ("%.2f"), for the page's text.
std::string format_number(const char* format, double v);
// A file's whole content, or an Error naming it.
Result<std::string> read_bytes(const std::string& path);

}  // namespace catra::report
