// Writes Ilme's default head (made by code, character/default_head.hpp) as a .b3d file.
// Run by the build: `ilme_make_default_head OUTPUT.b3d`.
#include <exception>
#include <iostream>

#include "ilme/character/b3d.hpp"
#include "ilme/character/default_head.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: ilme_make_default_head OUTPUT.b3d\n";
    return 2;
  }
  try {
    const ilme::character::Character head = ilme::character::makeDefaultHead();
    ilme::character::writeB3d(head, argv[1]);
  } catch (const std::exception& error) {
    std::cerr << "ilme_make_default_head: " << error.what() << '\n';
    return 1;
  }
  return 0;
}
