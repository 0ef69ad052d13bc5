#include "editor/common/png_write.h"

#include <cctype>
#include <cstdio>
#include <filesystem>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace mw::editor {

namespace {
extern "C" void append_png_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::string*>(context);
  try {
    out->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
  } catch (...) {
    out->clear();  // out of memory: the empty result is reported below
  }
}

// Checks the size, encodes with stb (`jpeg`: quality 92, else PNG) into memory, and writes the
// bytes through an OutputBatch.
bool encode_and_write(const std::string& path, std::uint32_t width, std::uint32_t height,
                      const std::vector<std::uint8_t>& rgba, bool jpeg, std::string& error,
                      const io::WritePolicy& policy) {
  const char* what = jpeg ? "JPEG" : "PNG";
  if (width == 0 || height == 0 || width > 65535 || height > 65535) {
    error = "image size " + std::to_string(width) + "x" + std::to_string(height) + " cannot be written as " + what;
    return false;
  }
  if (rgba.size() < std::size_t(width) * height * 4) {
    error = "image data smaller than " + std::to_string(width) + "x" + std::to_string(height);
    return false;
  }
  std::string bytes;
  const int ok = jpeg ? stbi_write_jpg_to_func(append_png_bytes, &bytes, int(width), int(height), 4, rgba.data(), 92)
                      : stbi_write_png_to_func(append_png_bytes, &bytes, int(width), int(height), 4, rgba.data(),
                                               int(width) * 4);
  if (!ok || bytes.empty()) {
    error = std::string("cannot encode the ") + what + " image for " + path;
    return false;
  }
  if (Status st = io::write_output_file(path, bytes, policy); !st) {
    error = st.error().to_string();
    return false;
  }
  return true;
}

}  // namespace

bool write_png_atomic(const std::string& path, std::uint32_t width, std::uint32_t height,
                      const std::vector<std::uint8_t>& rgba, std::string& error, const io::WritePolicy& policy) {
  return encode_and_write(path, width, height, rgba, false, error, policy);
}

const char* image_format_for(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return "png";
  if (ext == ".jpg" || ext == ".jpeg") return "jpeg";
  return nullptr;
}

bool write_image_atomic(const std::string& path, std::uint32_t width, std::uint32_t height,
                        const std::vector<std::uint8_t>& rgba, std::string& error, const io::WritePolicy& policy) {
  const char* format = image_format_for(path);
  if (!format) {
    error = path + ": unknown image extension; name the file .png or .jpg";
    return false;
  }
  return encode_and_write(path, width, height, rgba, std::string(format) == "jpeg", error, policy);
}

}  // namespace mw::editor
