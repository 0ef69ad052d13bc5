// Bindings of the non-shell elements' descriptor set (engine/renderer_others.cpp): solid
// boundary faces, their edges, beam/spring segments and mass points. Positions and edge nodes
// sit at the shell set's numbers (shared.h), so edge.vert / edge.frag draw the solids' edges
// as they draw the shells' wireframe. Push constants are shared.h's DrawPush.
#ifndef MW_SHADERS_OTHERS_SHARED_H
#define MW_SHADERS_OTHERS_SHARED_H

#include "shared.h"

#define MW_OTHERS_POSITIONS MW_BINDING_POSITIONS    // float xyz per node used by other elements (compact)
#define MW_OTHERS_FACE_COLOR 1                       // uint colour index per boundary face
#define MW_OTHERS_EDGE_NODES MW_BINDING_EDGE_NODES  // uvec2 node pair per unique edge of the boundary faces
#define MW_OTHERS_COLORS 3                           // vec4 per colour index: 0 neutral (field views), 1 + part
#define MW_OTHERS_LINES 4                            // uvec4 per segment: node a, node b, colour index, 0
#define MW_OTHERS_POINTS 5                           // uvec2 per point: node, colour index
#define MW_OTHERS_BINDING_COUNT 6

#define MW_VERTS_PER_OTHER_LINE 6   // a segment is a screen-space quad
#define MW_VERTS_PER_OTHER_POINT 6  // a point is a screen-space square, rounded in the fragment shader

#endif
