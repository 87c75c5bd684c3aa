#!/usr/bin/env python3
"""configgen: the ECU's constant table from a vehicle file and an estimator configuration file.

The ECU has no file system: the build writes the two files the host loads at run time
(busrange-ecu --vehicle/--config, docs/config.md) into a header of constexpr values,

    constexpr VehicleParams kEcuVehicle              (the vehicle file over kXcelsiorCharge40)
    constexpr estimator::EstimatorConfig kEcuConfig  (the configuration over its defaults)

each the defaults with the files' keys assigned in a constexpr function, so a key the C++
does not have fails the compile and a value the range checks refuse fails a static_assert.
Python standard library only (tomllib). ctest ecu_config_table_matches_files checks that the
table equals what the host loaders read from the same files (loaded_hash and field by field).

Usage: configgen.py --vehicle VEHICLE.toml --config CONFIG.toml --out HEADER [--namespace NS]
Errors: "file: what" (tomllib's own include line and column), exit status 1.
"""
import argparse
import os
import sys
import tomllib

# Vehicle tables: their axis keys (x, y), as visit_vehicle_params() names them.
TABLES = {"regen_efficiency_vs_soc": ("soc", "efficiency"), "cell_ocv_vs_soc": ("soc", "ocv_V")}
INT_FIELDS = {"cells_series", "cells_parallel"}
VEHICLE_SECTIONS = {"body", "wheel", "final_drive", "motor", "inverter", "battery", "aux", "range"}
# Configuration: the groups of config.hpp; faults.<signal> are the Signal enumerators.
CONFIG_GROUPS = {"soc", "rest", "layover", "resistance", "capacity", "speed", "window", "regen_clip", "thermal", "band", "service", "route"}
SIGNALS = ["vehicle_speed", "battery_current", "battery_voltage", "battery_temperature", "motor_inverter_current",
           "aux_inverter_current", "route_distance_to_go", "pack_voltage"]
UINT_FIELDS = {("route", "quota")}
BOOL_FIELDS = {"optional"}


class Error(Exception):
    pass


def number(path, key, v):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise Error(f"{path}: {key}: expected a number, got {type(v).__name__}")
    f = float(v)
    if f != f or f in (float("inf"), float("-inf")):
        raise Error(f"{path}: {key}: not finite")
    return repr(f)  # the shortest text that reads back as the same double


def load(path):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as e:
        raise Error(f"{path}: cannot open: {e.strerror}")
    except tomllib.TOMLDecodeError as e:
        raise Error(f"{path}: {e}")


def vehicle_lines(path):
    lines = []
    for section, table in load(path).items():
        if section not in VEHICLE_SECTIONS or not isinstance(table, dict):
            raise Error(f"{path}: unknown section [{section}]")
        for key, v in table.items():
            name = f"{section}.{key}"
            if key in TABLES:
                x_name, y_name = TABLES[key]
                if not isinstance(v, dict) or set(v) != {x_name, y_name}:
                    raise Error(f"{path}: {name}: expected {{ {x_name} = [...], {y_name} = [...] }}")
                xs = [number(path, f"{name}.{x_name}", x) for x in v[x_name]]
                ys = [number(path, f"{name}.{y_name}", y) for y in v[y_name]]
                if len(xs) != len(ys) or len(xs) < 2:
                    raise Error(f"{path}: {name}: {len(xs)} and {len(ys)} points")
                lines.append("  p." + key + " = {{" + ", ".join(xs) + "}, {" + ", ".join(ys) + "}, " + str(len(xs)) + "};")
            elif key in INT_FIELDS:
                if isinstance(v, bool) or not isinstance(v, int):
                    raise Error(f"{path}: {name}: expected an integer")
                lines.append(f"  p.{key} = {v};")
            else:
                lines.append(f"  p.{key} = {number(path, name, v)};")
    return lines


def signal_enumerator(name):
    return "k" + "".join(part.capitalize() for part in name.split("_"))


def config_lines(path):
    lines = []
    for group, table in load(path).items():
        if not isinstance(table, dict):
            raise Error(f"{path}: {group} must be a table")
        if group == "faults":
            for signal, keys in table.items():
                if signal not in SIGNALS or not isinstance(keys, dict):
                    raise Error(f"{path}: unknown signal [faults.{signal}]")
                target = f"c.faults.signals[estimator::index(estimator::Signal::{signal_enumerator(signal)})]"
                for key, v in keys.items():
                    name = f"faults.{signal}.{key}"
                    if key == "cycle_s":
                        raise Error(f"{path}: {name}: a signal's cycle time is the DBC's, not a setting")
                    if key in BOOL_FIELDS:
                        if not isinstance(v, bool):
                            raise Error(f"{path}: {name}: expected true or false")
                        lines.append(f"  {target}.{key} = {'true' if v else 'false'};")
                    else:
                        lines.append(f"  {target}.{key} = {number(path, name, v)};")
            continue
        if group not in CONFIG_GROUPS:
            raise Error(f"{path}: unknown group [{group}]")
        for key, v in table.items():
            name = f"{group}.{key}"
            if (group, key) in UINT_FIELDS:
                if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 0xFFFFFFFF:
                    raise Error(f"{path}: {name}: expected a 32-bit unsigned integer")
                lines.append(f"  c.{group}.{key} = {v}u;")
            else:
                lines.append(f"  c.{group}.{key} = {number(path, name, v)};")
    return lines


HEADER = """// Generated by tools/configgen/configgen.py from
//   {vehicle}
//   {config}
// Do not edit: change those files (docs/config.md). The ECU's vehicle and estimator settings.
#pragma once

#include "firmware/estimator/config.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace {namespace} {{

using ::busrange::VehicleParams;
using ::busrange::kXcelsiorCharge40;
namespace estimator = ::busrange::estimator;

constexpr VehicleParams make_ecu_vehicle() {{
  VehicleParams p = kXcelsiorCharge40;
{vehicle_lines}
  return p;
}}

constexpr estimator::EstimatorConfig make_ecu_config() {{
  estimator::EstimatorConfig c{{}};
{config_lines}
  return c;
}}

inline constexpr VehicleParams kEcuVehicle = make_ecu_vehicle();
inline constexpr estimator::EstimatorConfig kEcuConfig = make_ecu_config();
inline constexpr const char* kEcuVehicleFile = "{vehicle_name}";
inline constexpr const char* kEcuConfigFile = "{config_name}";

static_assert(first_invalid_field(kEcuVehicle) == nullptr, "the ECU's vehicle file has an invalid value");
static_assert(estimator::first_invalid_config_field(kEcuConfig) == nullptr,
              "the ECU's configuration file has an invalid value");

}}  // namespace {namespace}
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--namespace", default="busrange::generated", help="of the table (tests make a second one)")
    a = ap.parse_args()
    try:
        text = HEADER.format(vehicle=a.vehicle, config=a.config, vehicle_lines="\n".join(vehicle_lines(a.vehicle)),
                             config_lines="\n".join(config_lines(a.config)),
                             vehicle_name=os.path.basename(a.vehicle), config_name=os.path.basename(a.config),
                             namespace=a.namespace)
    except Error as e:
        print(e, file=sys.stderr)
        return 1
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    tmp = a.out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
