# Cross-compilation for a Cortex-M4F with Debian's arm-none-eabi toolchain (packages
# gcc-arm-none-eabi, libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib): bare metal, single
# precision hardware floating point, no exceptions, no RTTI, newlib-nano. Use it with
# cmake -DCMAKE_TOOLCHAIN_FILE=embedded/arm-none-eabi.cmake.

set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_SIZE arm-none-eabi-size)
# The compiler checks link a static library: there is no startup code to link a program with.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CTRL_CORTEX_M4F_FLAGS "-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb")
set(CMAKE_C_FLAGS_INIT "${CTRL_CORTEX_M4F_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${CTRL_CORTEX_M4F_FLAGS} -fno-exceptions -fno-rtti")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${CTRL_CORTEX_M4F_FLAGS} --specs=nano.specs -nostartfiles")
set(CMAKE_CXX_FLAGS_MINSIZEREL_INIT "-Os -DNDEBUG")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
