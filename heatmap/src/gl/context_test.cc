#include "gl/context.h"

#include <gtest/gtest.h>

#include <cmath>

namespace regard::heatmap::gl {
namespace {

// The machine this runs on has EGL and Mesa (./dev installs them): a context must come up, on
// llvmpipe here and on a GPU's driver elsewhere.
TEST(GlContext, AHeadlessCoreContextRunsAComputeShader) {
  auto c = Context::Create();
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  std::printf("EGL %s, %s, OpenGL %s\n", (*c)->platform().c_str(), (*c)->renderer().c_str(),
              (*c)->version().c_str());
  EXPECT_FALSE((*c)->renderer().empty());
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  EXPECT_GE(major * 10 + minor, 45);
  // exp(−x) for 1,024 values, computed by the GPU (or llvmpipe) into a buffer and read back.
  auto program = BuildProgram("exp.comp", {{GL_COMPUTE_SHADER, "exp.comp", R"(#version 450
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Values { float v[]; };
void main() { uint i = gl_GlobalInvocationID.x; v[i] = exp(-float(i) / 256.0); }
)"}});
  ASSERT_TRUE(program.ok()) << program.status().ToString();
  GLuint buffer = 0;
  glGenBuffers(1, &buffer);
  glBindBuffer(GL_SHADER_STORAGE_BUFFER, buffer);
  glBufferData(GL_SHADER_STORAGE_BUFFER, 1024 * sizeof(float), nullptr, GL_DYNAMIC_READ);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buffer);
  glUseProgram(*program);
  glDispatchCompute(1024 / 64, 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> v(1024);
  glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, 1024 * sizeof(float), v.data());
  ASSERT_TRUE(CheckGl("exp.comp").ok());
  double worst = 0;
  for (int i = 0; i < 1024; ++i)
    worst = std::max(worst, std::abs(v[i] - std::exp(-i / 256.0)) / std::exp(-i / 256.0));
  EXPECT_LT(worst, 1e-5);  // GLSL's exp is allowed 3 + 2|x| ulp; float has 6e-8 a ulp
  glDeleteBuffers(1, &buffer);
  glDeleteProgram(*program);
}

TEST(GlContext, FloatAtomicsSumInOneTexel) {
  // What the baker's splats need: 4,096 invocations each add 0.25 to one r32f texel (exact in float).
  auto c = Context::Create();
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_TRUE((*c)->HasExtension("GL_NV_shader_atomic_float"));
  auto program = BuildProgram("atomic.comp", {{GL_COMPUTE_SHADER, "atomic.comp", R"(#version 450
#extension GL_NV_shader_atomic_float : require
layout(local_size_x = 64) in;
layout(r32f, binding = 0) uniform image2D attention;
void main() { imageAtomicAdd(attention, ivec2(3, 1), 0.25); }
)"}});
  ASSERT_TRUE(program.ok()) << program.status().ToString();
  GLuint tex = 0;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32F, 8, 4);
  const std::vector<float> zero(32, 0.0f);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 8, 4, GL_RED, GL_FLOAT, zero.data());
  glBindImageTexture(0, tex, 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32F);
  glUseProgram(*program);
  glDispatchCompute(4096 / 64, 1, 1);
  glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
  std::vector<float> got(32);
  glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_FLOAT, got.data());
  ASSERT_TRUE(CheckGl("atomic.comp").ok());
  for (int i = 0; i < 32; ++i) EXPECT_EQ(got[i], i == 1 * 8 + 3 ? 1024.0f : 0.0f) << i;
  glDeleteTextures(1, &tex);
  glDeleteProgram(*program);
}

TEST(GlContext, ACompileErrorNamesTheShaderAndItsLine) {
  auto c = Context::Create();
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  auto program = BuildProgram("broken", {{GL_COMPUTE_SHADER, "splat.comp", R"(#version 450
layout(local_size_x = 1) in;
void main() {
  float a = sigma * 2.0;
}
)"}});
  ASSERT_FALSE(program.ok());
  const std::string m = program.status().message();
  EXPECT_EQ(m.rfind("splat.comp:4: ", 0), 0u) << m;
  EXPECT_NE(m.find("sigma"), std::string::npos) << m;
  // A GL error after a bad call is reported with what was being done.
  glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  glBufferData(GL_SHADER_STORAGE_BUFFER, 16, nullptr, GL_STATIC_DRAW);  // no buffer bound
  const Status s = CheckGl("uploading the attention buffer");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("uploading the attention buffer: GL_INVALID_OPERATION"), std::string::npos)
      << s.message();
  EXPECT_TRUE(CheckGl("after").ok());  // the error was taken
}

}  // namespace
}  // namespace regard::heatmap::gl
