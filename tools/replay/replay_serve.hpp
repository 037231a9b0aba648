#pragma once
// `replay --serve PORT`: the page on http://127.0.0.1:PORT/ for a quick look, until interrupted.
// Every GET is answered with the page; nothing else is served.
#include <string>

namespace sb::replay {

// Blocks. Throws std::runtime_error with one line when the port cannot be bound.
void serve_page(const std::string& html, int port);

}  // namespace sb::replay
