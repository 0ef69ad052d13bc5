// Pieces the selection parser and evaluator share (not part of the public API).
#pragma once

#include <string>
#include <string_view>

#include "core/base/result.h"

namespace mw::select::detail {

// An Error about `text` at 1-based `column`: the message with "(column N)", then two detail
// lines, an excerpt of at most about 80 characters around the column (control and non-ASCII
// bytes shown as '?', so the caret stays aligned; a 1e6-label list is not printed whole) and a
// caret under the column.
Error expression_error(ErrorCode code, std::string_view text, int column, std::string message);

}  // namespace mw::select::detail
