// mapless-agent: one robot's agent process (see mapless/dds/agent_main.hpp).
#include "mapless/dds/agent_main.hpp"

int main(int argc, char** argv) { return mapless::dds::agent_main(argc, argv); }
