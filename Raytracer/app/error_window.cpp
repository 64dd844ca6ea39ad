// The error window (show_error in window.h) and the windows' text helpers.
#include <filesystem>
#include <sstream>

#include <SFML/Graphics.hpp>

#include "signals.h"
#include "window.h"
#include "window_text.h"

namespace rt::app {

namespace fs = std::filesystem;

bool load_font(sf::Font& font) {
    for (const char* f : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf",
                          "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf", "/Library/Fonts/Arial.ttf",
                          "/System/Library/Fonts/Supplemental/Arial.ttf", "C:/Windows/Fonts/arial.ttf"})
        if (fs::exists(f) && font.loadFromFile(f)) return true;
    return false;
}

std::string wrap(const std::string& message, std::size_t width) {
    std::string out, line;
    std::istringstream words(message);
    for (std::string w; words >> w;) {
        if (!line.empty() && line.size() + 1 + w.size() > width) {
            out += line + "\n";
            line.clear();
        }
        line += (line.empty() ? "" : " ") + w;
    }
    return out + line;
}

void show_error(const std::string& message) {
    quiet_sfml_notes();
    sf::RenderWindow w(sf::VideoMode(760, 220), "raytracer: " + message.substr(0, 300));
    keep_gl_driver_loaded();
    w.setFramerateLimit(30);
    const sf::VideoMode desk = sf::VideoMode::getDesktopMode();
    w.setPosition({int(desk.width - 760) / 2, int(desk.height - 220) / 2});
    sf::Font font;
    const bool has_font = load_font(font);
    while (w.isOpen()) {
        for (sf::Event e; w.pollEvent(e);)
            if (e.type == sf::Event::Closed || e.type == sf::Event::KeyPressed) w.close();
        if (cancel_flag()) w.close();
        if (!w.isOpen()) break;
        w.clear(sf::Color(24, 24, 24));
        if (has_font) {
            sf::Text text(wrap(message, 90) + "\n\nAny key closes this window.", font, 14);
            text.setFillColor(sf::Color(255, 140, 120));
            text.setPosition(16, 16);
            w.draw(text);
        }
        w.display();
    }
}

}  // namespace rt::app
