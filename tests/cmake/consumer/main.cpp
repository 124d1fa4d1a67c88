#include <graspmap/object/mesh.hpp>
#include <graspmap/object/mass_properties.hpp>
#include <cstdio>
int main() { std::printf("%g\n", graspmap::object::massProperties(graspmap::object::makeBox({1,2,3})).signed_volume); }
