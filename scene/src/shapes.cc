#include "regard/scene/shapes.h"

#include <cmath>

namespace regard::scene {

Mesh UvSphere(double radius, int slices, int stacks, bool inward) {
  Mesh m;
  m.name = "sphere";
  for (int i = 0; i <= stacks; ++i) {
    const double th = kPi * i / stacks;
    for (int j = 0; j <= slices; ++j) {
      const double ph = 2 * kPi * j / slices;
      m.positions.emplace_back(radius * std::sin(th) * std::cos(ph), radius * std::cos(th),
                               radius * std::sin(th) * std::sin(ph));
      m.uv[0].emplace_back(static_cast<float>(j) / static_cast<float>(slices),
                           static_cast<float>(i) / static_cast<float>(stacks));
    }
  }
  auto at = [&](int i, int j) { return static_cast<std::uint32_t>(i * (slices + 1) + j); };
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      // (θ, φ) → (θ + 1, φ) → (θ + 1, φ + 1) winds inward. At the poles one triangle of each quad
      // has two vertices at the pole (no area) and is left out.
      if (i < stacks - 1) {  // the triangle with two vertices on the ring below
        if (inward)
          m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
        else
          m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j + 1), at(i + 1, j)});
      }
      if (i > 0) {  // the triangle with two vertices on the ring above
        if (inward)
          m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        else
          m.indices.insert(m.indices.end(), {at(i, j), at(i, j + 1), at(i + 1, j + 1)});
      }
    }
  m.primitives.push_back(Primitive{0, static_cast<std::uint32_t>(m.triangle_count()), -1, {true, false}});
  return m;
}

Mesh Rectangle(double width, double height) {
  Mesh m;
  m.name = "rectangle";
  const auto x = static_cast<float>(width / 2), y = static_cast<float>(height / 2);
  m.positions = {{-x, -y, 0}, {x, -y, 0}, {x, y, 0}, {-x, y, 0}};
  m.uv[0] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.primitives.push_back(Primitive{0, 2, -1, {true, false}});
  return m;
}

int AddNode(Scene* scene, Mesh mesh, const std::string& name, const Vec3d& translation) {
  scene->meshes.push_back(std::move(mesh));
  Node n;
  n.name = name;
  n.mesh = static_cast<int>(scene->meshes.size()) - 1;
  n.translation = translation;
  scene->nodes.push_back(n);
  const int index = static_cast<int>(scene->nodes.size()) - 1;
  scene->roots.push_back(index);
  return index;
}

}  // namespace regard::scene
