//! Beyond both papers: one particle filter that uses the objects (GLSOR-3D) and the room's
//! layout (the horizontal depth scan, as the hybrid-map paper's fine pose does) together, and
//! says "two places are possible" when it cannot yet tell.
