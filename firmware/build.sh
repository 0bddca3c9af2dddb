#!/usr/bin/env bash
# Build the tuktuk UNO firmware without arduino-cli, from Debian's gcc-avr, avr-libc and
# arduino-core-avr 1.8.7 (flags of that core's platform.txt and boards.txt, board "uno"), plus
# the host programs: the protocol vectors tool and the simavr harness.
#
#   bash firmware/build.sh            # build/tuktuk.{elf,hex}, tuktuk_profile.elf, host tools
#   TT_DEFINES="-DTT_RATE_HZ=480" TT_NAME=tuktuk_480 bash firmware/build.sh --sketch-only
#
# Prints flash and RAM use; exits non-zero when the sketch does not build or does not fit the
# UNO (32256 B flash with the optiboot bootloader, 2048 B RAM minus TT_STACK_MARGIN for the
# stack). Objects of the Arduino core are cached in build/core (rebuilt when flags change).
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
out="$here/build"
core_root="${ARDUINO_AVR:-/usr/share/arduino/hardware/arduino/avr}"
core="$core_root/cores/arduino"
variant="$core_root/variants/standard"
wire="$core_root/libraries/Wire/src"
name="${TT_NAME:-tuktuk}"
defines="${TT_DEFINES:-}"
sketch_only=0
[ "${1:-}" = "--sketch-only" ] && sketch_only=1

FLASH_MAX=32256          # boards.txt uno.upload.maximum_size
RAM_MAX=2048             # boards.txt uno.upload.maximum_data_size
STACK_MARGIN="${TT_STACK_MARGIN:-512}"   # RAM left free for the stack and Wire/Serial locals

for tool in avr-gcc avr-g++ avr-gcc-ar avr-objcopy avr-size; do
    command -v "$tool" >/dev/null || { echo "build.sh: $tool not found (apt-get install gcc-avr avr-libc)" >&2; exit 1; }
done
[ -d "$core" ] || { echo "build.sh: Arduino core not found at $core (apt-get install arduino-core-avr)" >&2; exit 1; }

mkdir -p "$out/core"
common="-mmcu=atmega328p -DF_CPU=16000000L -DARDUINO=10807 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR"
incs="-I$core -I$variant -I$wire -I$wire/utility -I$here/protocol"
cflags="-c -g -Os -Wall -std=gnu11 -ffunction-sections -fdata-sections -flto -fno-fat-lto-objects $common"
cxxflags="-c -g -Os -Wall -std=gnu++11 -fpermissive -fno-exceptions -ffunction-sections -fdata-sections -fno-threadsafe-statics -Wno-error=narrowing -flto $common"
# gcc-avr 5.4 lacks DECIMAL_DIG in <float.h> for WString.cpp.
core_extra="-w -DDECIMAL_DIG=__DECIMAL_DIG__"

# ---- the Arduino core + Wire, archived once per flag set -------------------------------------
stamp="$(echo "$cflags $cxxflags $core_extra $core_root" | md5sum | cut -c1-12)"
if [ ! -f "$out/core/core-$stamp.a" ]; then
    rm -f "$out"/core/*.o "$out"/core/core-*.a
    jobs=()
    for src in "$core"/*.c "$wire/utility/twi.c"; do
        avr-gcc $cflags $core_extra $incs "$src" -o "$out/core/$(basename "$src").o" & jobs+=($!)
    done
    for src in "$core"/*.cpp "$wire/Wire.cpp"; do
        avr-g++ $cxxflags $core_extra $incs "$src" -o "$out/core/$(basename "$src").o" & jobs+=($!)
        if [ ${#jobs[@]} -ge 4 ]; then wait "${jobs[0]}"; jobs=("${jobs[@]:1}"); fi
    done
    for src in "$core"/*.S; do
        avr-gcc -c -g -x assembler-with-cpp -flto $common $incs "$src" -o "$out/core/$(basename "$src").o"
    done
    for j in "${jobs[@]}"; do wait "$j"; done
    # Wire must not go into the archive with the core only: keep Wire objects separate so the
    # linker sees them as sketch libraries (as the IDE does).
    avr-gcc-ar rcs "$out/core/core-$stamp.a" $(ls "$out"/core/*.o | grep -v -e '/Wire.cpp.o$' -e '/twi.c.o$')
fi
core_a="$out/core/core-$stamp.a"

# ---- one sketch build ---------------------------------------------------------------------------
build_sketch() {  # name extra-defines
    local n="$1" extra="$2" obj="$out/obj-$1"
    mkdir -p "$obj"
    # The .ino is C++ once <Arduino.h> is prepended (what the IDE's preprocessor does).
    { echo '#include <Arduino.h>'; echo "#line 1 \"$here/tuktuk/tuktuk.ino\""; cat "$here/tuktuk/tuktuk.ino"; } > "$obj/tuktuk.ino.cpp"
    avr-g++ $cxxflags -Wextra $extra $incs -I"$here/tuktuk" "$obj/tuktuk.ino.cpp" -o "$obj/tuktuk.ino.cpp.o"
    local sketch_objs=("$obj/tuktuk.ino.cpp.o")
    for src in "$here"/tuktuk/*.cpp; do   # the sketch's other files, as the IDE compiles them
        avr-g++ $cxxflags -Wextra $extra $incs -I"$here/tuktuk" "$src" -o "$obj/$(basename "$src").o"
        sketch_objs+=("$obj/$(basename "$src").o")
    done
    avr-gcc $cflags -Wextra $extra $incs "$here/protocol/tuktuk_protocol.c" -o "$obj/tuktuk_protocol.c.o"
    avr-gcc -w -Os -g -flto -fuse-linker-plugin -Wl,--gc-sections -mmcu=atmega328p \
        -o "$out/$n.elf" "${sketch_objs[@]}" "$obj/tuktuk_protocol.c.o" \
        "$out/core/Wire.cpp.o" "$out/core/twi.c.o" "$core_a" -L"$out" -lm
    avr-objcopy -O ihex -R .eeprom "$out/$n.elf" "$out/$n.hex"
    local text data bss flash ram
    read -r text data bss < <(avr-size -B "$out/$n.elf" | awk 'NR==2 {print $1, $2, $3}')
    flash=$((text + data)); ram=$((data + bss))
    printf 'build.sh: %s.elf flash %d / %d B (%d%%), RAM %d / %d B (%d%%, %d B left for the stack)\n' \
        "$n" "$flash" "$FLASH_MAX" $((100 * flash / FLASH_MAX)) "$ram" "$RAM_MAX" \
        $((100 * ram / RAM_MAX)) $((RAM_MAX - ram))
    if [ "$flash" -gt "$FLASH_MAX" ]; then
        echo "build.sh: $n does not fit the UNO's flash ($flash > $FLASH_MAX B)" >&2; return 1
    fi
    if [ $((ram + STACK_MARGIN)) -gt "$RAM_MAX" ]; then
        echo "build.sh: $n leaves less than $STACK_MARGIN B RAM for the stack ($ram B static)" >&2; return 1
    fi
}

build_sketch "$name" "$defines"
[ "$sketch_only" = 1 ] && exit 0
if [ "$name" = tuktuk ]; then
    build_sketch tuktuk_profile "-DTT_PROFILE $defines"
fi

# ---- Arduino IDE bundle: the sketch folder with the protocol files beside it -------------------
mkdir -p "$out/ide/tuktuk"
cp "$here"/tuktuk/*.ino "$here"/tuktuk/*.h "$here"/tuktuk/*.cpp "$here/protocol/tuktuk_protocol.c" \
    "$here/protocol/tuktuk_protocol.h" "$out/ide/tuktuk/"

# ---- host programs ---------------------------------------------------------------------------------
hostcc="${CC:-gcc}"
if command -v "$hostcc" >/dev/null; then
    "$hostcc" -std=c99 -O2 -Wall -Wextra -I"$here/protocol" "$here/host/tuktuk_vectors.c" \
        "$here/protocol/tuktuk_protocol.c" -o "$out/tuktuk_vectors"
    echo "build.sh: host vectors tool $out/tuktuk_vectors"
    if [ -f /usr/include/simavr/sim_avr.h ]; then
        "$hostcc" -std=gnu99 -O2 -Wall -Wextra -I/usr/include/simavr "$here/sim/tuktuk_sim.c" \
            -o "$out/tuktuk_sim" -lsimavr -lutil -lpthread -lm
        echo "build.sh: simavr harness $out/tuktuk_sim"
    else
        echo "build.sh: libsimavr-dev missing, simavr harness not built" >&2
    fi
fi
