/* Lua bindings of the kernel (in progress). */
#include "ns_lua.h"

void nslua_register_kernel(lua_State* L) { (void)L; }
