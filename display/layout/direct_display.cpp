#include "display/layout/direct_display.h"

namespace catra {

DirectDisplay::DirectDisplay(Prototype prototype, LayoutOptions options) : layout_(std::move(prototype), options) {}

}  // namespace catra
