// PNG output of the executables (render pictures, ID images, editor screenshots): encoded in
// memory, then written through an OutputBatch (core/io/output_files.h), so a crash or a full
// disk never leaves a half-written image, and the target rules of every output apply (regular
// files only, never a file the command read, read-only files only with --force).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/io/output_files.h"

namespace mw::editor {

// Writes `rgba` (width * height * 4 bytes, rows top to bottom) to `path`. On failure returns
// false with the reason in `error` and leaves the target as it was and no file behind.
bool write_png_atomic(const std::string& path, std::uint32_t width, std::uint32_t height,
                      const std::vector<std::uint8_t>& rgba, std::string& error,
                      const io::WritePolicy& policy = {});

// The image format an output path names: "png", "jpeg", or nullptr for any other extension.
const char* image_format_for(const std::string& path);

// Writes `rgba` as PNG or JPEG (quality 92, alpha dropped), as the extension of `path` says
// (image_format_for); an error for another extension.
bool write_image_atomic(const std::string& path, std::uint32_t width, std::uint32_t height,
                        const std::vector<std::uint8_t>& rgba, std::string& error,
                        const io::WritePolicy& policy = {});

}  // namespace mw::editor
