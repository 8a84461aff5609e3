// Version numbers of the plugin boundary.
//
// ABI: bumped whenever anything a plugin and the runtime share changes layout: the C descriptor
// table in plugin.h, the Node/Context vtables, Contract, Options, Packet or any message struct.
// The loader accepts a library only if its ABI number equals the runtime's.
//
// API: bumped when something is added in a backward-compatible way (a new message type, a new
// helper). A library built against an older API loads into a newer runtime; a newer one does not.
#pragma once

// ABI 2: Contract records whether a node declared its queue; Matches carries the packets it joins.
// API 2: roadwork/output_file.h, roadwork/json.h, Matches::contour_of / detection_of.
// API 3: PointCloud / CloudPoint (POINT_CLOUD).
// ABI 3: LidarObject::height and ContourBox::height (a point-cloud LiDAR measures heights).
#define ROADWORK_ABI_VERSION 3
#define ROADWORK_API_VERSION 3

#define ROADWORK_VERSION_STRING "0.1.0"
