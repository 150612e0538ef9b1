#pragma once
// milepost-map's commands beside its main: `render`, the map drawn as a PNG.
#include <string>
#include <vector>

namespace milepost::map_tool {

constexpr const char* kProgram = "milepost-map";

// milepost-map render DIR --out FILE.png [--resolution M]
int cmd_render(const std::vector<std::string>& argv);

}  // namespace milepost::map_tool
