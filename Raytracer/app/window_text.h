#pragma once
// Text in the windows: the font, line wrapping (window.cpp and error_window.cpp).
#include <string>

#include <SFML/Graphics/Font.hpp>

namespace rt::app {

// DejaVu Sans (Debian's fonts-dejavu-core) or the system's Arial; false when none loads.
bool load_font(sf::Font& font);

// message broken into lines of at most width characters, at spaces.
std::string wrap(const std::string& message, std::size_t width);

}  // namespace rt::app
