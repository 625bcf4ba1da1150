//! Pictures: the optimal path as SVG and the synthesis map as PNG.
