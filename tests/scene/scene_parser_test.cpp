#include <gtest/gtest.h>
#include "renderer/scene/scene_parser.h"
TEST(SceneParser, EmptySceneHasDefaults) {
  const auto s = facefarm::parse_scene("", "empty.toml", ".");
  EXPECT_EQ(s.render.width, 640);
}
