/* The build's description for gis --version and every output header (commands.h). */
#include <stdio.h>

#include "commands.h"
#include "gis/gis_state.h"

#ifndef GIS_VERSION
#define GIS_VERSION "unknown"
#endif

const char *gis_build_description(void)
{
    static char text[160];
    if (text[0] == '\0') {
        snprintf(text, sizeof text, "gis %s, %s precision, %d states", GIS_VERSION,
                 sizeof(gis_real) == sizeof(double) ? "double" : "single", (int)GIS_NX);
    }
    return text;
}
