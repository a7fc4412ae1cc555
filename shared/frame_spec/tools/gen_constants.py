#!/usr/bin/env python3
"""Generate the three codecs' constants from shared/frame_spec/spec.json (the one source of truth).

Run: python3 shared/frame_spec/tools/gen_constants.py [--check]
Writes
  firmware/lib/frame_spec/src/moladis/frame_spec/spec_constants.h   (C++, namespace moladis::frame_spec::spec)
  server/moladis/frames/spec_constants.py                            (Python)
  web/src/frame-spec/spec-constants.ts                               (TypeScript)
`--check` writes nothing: it exits 1 naming every file that differs from what spec.json gives
(tests/conformance/run and server/tests/frames/test_spec_constants.py run it that way).

Every top-level section of spec.json that has a "commands" table contributes its commands (the
top-level table, signed_captures and vault today); ops must not clash. The signed_captures section's
frame type, sizes and header flag are generated too (SPEC 13).
Standard library only: it runs before any install.
"""

from __future__ import annotations

import argparse
import json
import pprint
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
SPEC = REPO / "shared" / "frame_spec" / "spec.json"
OUT_CPP = REPO / "firmware/lib/frame_spec/src/moladis/frame_spec/spec_constants.h"
OUT_PY = REPO / "server/moladis/frames/spec_constants.py"
OUT_TS = REPO / "web/src/frame-spec/spec-constants.ts"
FIELD_BYTES = {"u8": 1, "u16": 2, "u32": 4, "u64": 8, "i8": 1, "i16": 2, "i32": 4, "i64": 8}


def field_bytes(kind: str) -> int:
    """Bytes of one command field: the fixed-width integers above, or "bytesN" (N raw bytes)."""
    if kind.startswith("bytes"):
        return int(kind[len("bytes"):])
    return FIELD_BYTES[kind]


def commands(spec: dict) -> list[tuple[str, int, list[tuple[str, str]]]]:
    """(name, op, fields) of every command of every section, sorted by op."""
    out: dict[str, tuple[int, list[tuple[str, str]]]] = {}
    tables = [spec["commands"]] + [v["commands"] for k, v in spec.items()
                                   if k != "commands" and isinstance(v, dict) and isinstance(v.get("commands"), dict)]
    for table in tables:
        for name, c in table.items():
            if name in out:
                raise SystemExit(f"spec.json: command {name!r} defined twice")
            out[name] = (int(c["op"]), [(f, t) for f, t in c["fields"]])
    ops = [op for op, _ in out.values()]
    if len(set(ops)) != len(ops):
        raise SystemExit(f"spec.json: command ops clash: {sorted(ops)}")
    return sorted(((n, op, f) for n, (op, f) in out.items()), key=lambda x: x[1])


def model(spec: dict) -> dict:
    """Everything the codecs read, flattened to named values (ints, strings, lists, dicts)."""
    vault = spec["vault"]
    status = spec["status"]
    by_version = {int(k): v for k, v in status["bytes_by_version"].items()}
    by_version[3] = vault["status_v3"]["bytes"]
    status_offsets = {name: off for name, off, _ in status["fields"] + vault["status_v3"]["fields"]}
    summary = vault["throw_summary"]
    signed = spec["signed_captures"]
    gatt = dict(spec["gatt"])
    gatt.update(vault["gatt"])
    cmds = commands(spec)
    scales = []
    for model_name, s in spec["sensor_scales"].items():
        scales += [(model_name, "accel", int(r), v) for r, v in s["accel_scale_ng"].items()]
        scales += [(model_name, "gyro", int(r), v) for r, v in s["gyro_scale_udps"].items()]
    return {
        "spec_version": spec["spec_version"],
        "spec_version_highg": spec["spec_version_highg"],
        "gatt_uuids": {k: v for k, v in gatt.items() if k != "name_prefix" and not v.startswith("0x")},
        "gatt_short": {k: int(v, 16) for k, v in gatt.items() if v.startswith("0x")},
        "name_prefix": gatt["name_prefix"],
        "transport": spec["transport"],
        "frame_header_bytes": spec["frame_header_bytes"],
        "frame_types": spec["frame_types"],
        "header_body_bytes": spec["session_header"]["body_bytes"],
        "header_v2_body_bytes": spec["session_header"]["body_bytes_v2"],
        "flag_has_mag": spec["session_header"]["flags"]["has_mag"],
        "raw_prefix_bytes": spec["raw_samples"]["prefix_bytes"],
        "raw_sample_bytes": spec["raw_samples"]["sample_bytes"],
        "raw_sample_bytes_with_mag": spec["raw_samples"]["sample_bytes_with_mag"],
        "trajectory_sample_bytes": spec["trajectory"]["sample_bytes"],
        "end_body_bytes": spec["session_end"]["body_bytes"],
        "highg_prefix_bytes": spec["highg_samples"]["prefix_bytes"],
        "highg_sample_bytes": spec["highg_samples"]["sample_bytes"],
        "sensor_models": spec["sensor_models"],
        "highg_parts": spec["highg_parts"],
        "sensor_scales": scales,
        "sensor_mag": {k: [s["mag_range_uT"], s["mag_scale_pT"]] for k, s in spec["sensor_scales"].items()},
        "error_codes": spec["error_codes"],
        "status_version": max(by_version),
        "status_bytes_by_version": by_version,
        "status_offsets": status_offsets,
        "states": status["states"],
        "results": status["results"],
        "status_imus": status["imus"],
        "status_highg": status["highg"],
        "free_heap_unknown": status["free_heap_unknown"],
        "modes": vault["modes"],
        "vault_flags": vault["status_v3"]["vault_flags"],
        "summary_version": summary["version"],
        "summary_bytes": summary["bytes"],
        "summary_offsets": {name: off for name, off, _ in summary["fields"]},
        "summary_flags": summary["flags"],
        "summary_no_speed": summary["no_speed"],
        "commands": cmds,
        "flag_signed": spec["session_header"]["flags"]["signed"],
        "flag_end_anchored": spec["session_header"]["flags"]["end_anchored"],
        "signature_frame_type": signed["frame_type"],
        "signature_body_bytes": signed["signature"]["body_bytes"],
        "hmac_bytes": signed["hmac_bytes"],
        "secret_bytes": signed["secret_bytes"],
        "key_id_forget": signed["key_id_forget"],
    }


def camel(name: str) -> str:
    return "".join(p[:1].upper() + p[1:] for p in name.replace(".", "_").split("_"))


def cpp_str_list(name: str, items: list[str]) -> list[str]:
    body = ", ".join(f'"{s}"' for s in items)
    return [f"constexpr const char* {name}[] = {{{body}}};", f"constexpr uint8_t {name}Count = {len(items)};"]


def render_cpp(m: dict) -> str:
    L = ["// GENERATED by shared/frame_spec/tools/gen_constants.py from shared/frame_spec/spec.json: do not edit.",
         "// Change spec.json and re-run the script; tests/conformance/run fails when this file differs.",
         "#pragma once", "", "#include <stddef.h>", "#include <stdint.h>", "",
         "namespace moladis {", "namespace frame_spec {", "namespace spec {", ""]
    L += [f"constexpr uint8_t kSpecVersion = {m['spec_version']};",
          f"constexpr uint8_t kSpecVersionHighG = {m['spec_version_highg']};", "", "// GATT (SPEC 2)."]
    L += [f'constexpr const char* kUuid{camel(k)} = "{v}";' for k, v in m["gatt_uuids"].items()]
    L += [f"constexpr uint16_t kUuid{camel(k)} = 0x{v:04X};" for k, v in m["gatt_short"].items()]
    L += [f'constexpr const char* kNamePrefix = "{m["name_prefix"]}";', "", "// Transport (SPEC 3)."]
    L += [f"constexpr uint32_t k{camel(k)} = {v};" for k, v in m["transport"].items()]
    L += ["", "// Session stream (SPEC 4).", f"constexpr uint32_t kFrameHeaderBytes = {m['frame_header_bytes']};"]
    L += [f"constexpr uint8_t kFrameType{camel(k)} = 0x{v:02X};" for k, v in m["frame_types"].items()]
    for key in ("header_body_bytes", "header_v2_body_bytes", "raw_prefix_bytes", "raw_sample_bytes",
                "raw_sample_bytes_with_mag", "trajectory_sample_bytes", "end_body_bytes", "highg_prefix_bytes",
                "highg_sample_bytes"):
        L.append(f"constexpr uint32_t k{camel(key)} = {m[key]};")
    L.append(f"constexpr uint8_t kFlagHasMag = 0x{m['flag_has_mag']:02X};")
    L.append(f"constexpr uint8_t kFlagSigned = 0x{m['flag_signed']:02X};")
    L.append(f"constexpr uint8_t kFlagEndAnchored = 0x{m['flag_end_anchored']:02X};")
    L += [f"constexpr uint8_t kSensorModel{camel(k)} = {v};" for k, v in m["sensor_models"].items()]
    L += [f"constexpr uint8_t kHighGPart{camel(k)} = {v};" for k, v in m["highg_parts"].items()]
    L += ["", "// Scale an encoder writes per model and range (SPEC 4.1): accel in ng/LSB, gyro in udps/LSB.",
          "struct SensorScale {", "  uint8_t sensor_model;", "  bool gyro;  // false: accelerometer",
          "  uint16_t range;  // g or dps", "  uint32_t scale;  // ng or udps per LSB", "};",
          "constexpr SensorScale kSensorScales[] = {"]
    L += [f"    {{{m['sensor_models'][mod]}, {'true' if kind == 'gyro' else 'false'}, {r}, {v}}},"
          for mod, kind, r, v in m["sensor_scales"]]
    L += ["};", f"constexpr size_t kSensorScaleCount = {len(m['sensor_scales'])};",
          "// Magnetometer range (uT) and scale (pT/LSB) per model; 0, 0 without one.",
          "struct SensorMag {", "  uint8_t sensor_model;", "  uint16_t range_ut;", "  uint32_t scale_pt;", "};",
          "constexpr SensorMag kSensorMags[] = {"]
    L += [f"    {{{m['sensor_models'][k]}, {r}, {v}}}," for k, (r, v) in m["sensor_mag"].items()]
    L += ["};", "",
          "// Error codes (SPEC 11), in FrameResult order after Ok."]
    L += cpp_str_list("kErrorCodes", m["error_codes"])
    L += ["", "// Status (SPEC 7).", f"constexpr uint8_t kStatusVersionMax = {m['status_version']};"]
    L += [f"constexpr size_t kStatusBytesV{v} = {b};" for v, b in sorted(m["status_bytes_by_version"].items())]
    L += [f"constexpr uint32_t kStatusAt{camel(k)} = {v};" for k, v in m["status_offsets"].items()]
    L += cpp_str_list("kDeviceStates", m["states"]) + cpp_str_list("kCommandResults", m["results"])
    L += cpp_str_list("kStatusImus", m["status_imus"]) + cpp_str_list("kStatusHighG", m["status_highg"])
    L += cpp_str_list("kModes", m["modes"])
    L += [f"constexpr uint8_t kVaultFlag{camel(k)} = 0x{v:02X};" for k, v in m["vault_flags"].items()]
    L.append(f"constexpr uint8_t kVaultFlagsKnown = 0x{sum(m['vault_flags'].values()):02X};")
    L.append(f"constexpr uint16_t kFreeHeapUnknown = {m['free_heap_unknown']};")
    L += ["", "// Throw summary (the throws characteristic).",
          f"constexpr uint8_t kSummaryVersion = {m['summary_version']};",
          f"constexpr size_t kSummaryBytes = {m['summary_bytes']};"]
    L += [f"constexpr uint32_t kSummaryAt{camel(k)} = {v};" for k, v in m["summary_offsets"].items()]
    L += [f"constexpr uint8_t kSummaryFlag{camel(k)} = 0x{v:02X};" for k, v in m["summary_flags"].items()]
    L.append(f"constexpr uint8_t kSummaryFlagsKnown = 0x{sum(m['summary_flags'].values()):02X};")
    L.append(f"constexpr uint16_t kSummaryNoSpeed = {m['summary_no_speed']};")
    L += ["", "// Signed captures (SPEC 13, spec.json signed_captures).",
          f"constexpr uint8_t kFrameTypeSignature = 0x{m['signature_frame_type']:02X};",
          f"constexpr uint32_t kSignatureBodyBytes = {m['signature_body_bytes']};",
          f"constexpr uint32_t kHmacBytes = {m['hmac_bytes']};",
          f"constexpr uint32_t kDeviceSecretBytes = {m['secret_bytes']};",
          f"constexpr uint32_t kKeyIdForget = {m['key_id_forget']};"]
    L += ["", "// Control commands (SPEC 6): op byte and length with the op byte.",
          "struct CommandInfo {", "  const char* name;", "  uint8_t op;", "  uint8_t bytes;", "};",
          "constexpr CommandInfo kCommands[] = {"]
    L += [f'    {{"{n}", 0x{op:02X}, {1 + sum(field_bytes(t) for _, t in f)}}},' for n, op, f in m["commands"]]
    L += ["};", f"constexpr size_t kCommandCount = {len(m['commands'])};"]
    L += [f"constexpr uint8_t kOp{camel(n)} = 0x{op:02X};" for n, op, _ in m["commands"]]
    L.append(f"constexpr size_t kCommandBytesMax = {max(1 + sum(field_bytes(t) for _, t in f) for _, _, f in m['commands'])};")
    L += ["", "}  // namespace spec", "}  // namespace frame_spec", "}  // namespace moladis", ""]
    return "\n".join(L)


def render_py(m: dict) -> str:
    struct_of = {"u8": "B", "u16": "H", "u32": "I", "u64": "Q"}
    struct_of.update({t: f"{field_bytes(t)}s" for _, _, fields in m["commands"] for _, t in fields if t.startswith("bytes")})
    L = ['"""GENERATED by shared/frame_spec/tools/gen_constants.py from shared/frame_spec/spec.json: do not edit.',
         "", 'Change spec.json and re-run the script; tests/conformance/run fails when this file differs."""', "",
         "from __future__ import annotations", ""]

    def put(name: str, value: object, annotation: str = "") -> None:
        head = f"{name}{(': ' + annotation) if annotation else ''} = "
        L.append(head + pprint.pformat(value, width=110 - len(head), sort_dicts=False).replace("\n", "\n" + " " * len(head)))

    put("SPEC_VERSION", m["spec_version"])
    put("SPEC_VERSION_HIGHG", m["spec_version_highg"])
    put("GATT_UUIDS", m["gatt_uuids"], "dict[str, str]")
    put("GATT_SHORT", m["gatt_short"], "dict[str, int]")
    put("NAME_PREFIX", m["name_prefix"])
    put("TRANSPORT", m["transport"], "dict[str, int]")
    put("FRAME_HEADER_BYTES", m["frame_header_bytes"])
    put("FRAME_TYPES", m["frame_types"], "dict[str, int]")
    for key in ("header_body_bytes", "header_v2_body_bytes", "raw_prefix_bytes", "raw_sample_bytes",
                "raw_sample_bytes_with_mag", "trajectory_sample_bytes", "end_body_bytes", "highg_prefix_bytes",
                "highg_sample_bytes", "flag_has_mag", "flag_signed", "flag_end_anchored", "signature_frame_type",
                "signature_body_bytes",
                "hmac_bytes", "secret_bytes", "key_id_forget"):
        put(key.upper(), m[key])
    put("SENSOR_MODELS", m["sensor_models"], "dict[str, int]")
    put("HIGHG_PARTS", m["highg_parts"], "dict[str, int]")
    scales: dict = {}
    for mod, kind, r, v in m["sensor_scales"]:
        scales.setdefault(mod, {}).setdefault("gyro_scale_udps" if kind == "gyro" else "accel_scale_ng", {})[r] = v
    put("SENSOR_SCALES", scales, "dict[str, dict[str, dict[int, int]]]")
    L.append("# model -> (mag_range_uT, mag_scale_pT); (0, 0) without a magnetometer.")
    put("SENSOR_MAG", {k: tuple(v) for k, v in m["sensor_mag"].items()}, "dict[str, tuple[int, int]]")
    put("ERROR_CODES", tuple(m["error_codes"]), "tuple[str, ...]")
    put("STATUS_VERSION", m["status_version"])
    put("STATUS_BYTES_BY_VERSION", m["status_bytes_by_version"], "dict[int, int]")
    put("STATUS_OFFSETS", m["status_offsets"], "dict[str, int]")
    put("STATES", tuple(m["states"]), "tuple[str, ...]")
    put("RESULTS", tuple(m["results"]), "tuple[str, ...]")
    put("STATUS_IMUS", tuple(m["status_imus"]), "tuple[str, ...]")
    put("STATUS_HIGHG", tuple(m["status_highg"]), "tuple[str, ...]")
    put("FREE_HEAP_UNKNOWN", m["free_heap_unknown"])
    put("MODES", tuple(m["modes"]), "tuple[str, ...]")
    put("VAULT_FLAGS", m["vault_flags"], "dict[str, int]")
    put("SUMMARY_VERSION", m["summary_version"])
    put("SUMMARY_BYTES", m["summary_bytes"])
    put("SUMMARY_OFFSETS", m["summary_offsets"], "dict[str, int]")
    put("SUMMARY_FLAGS", m["summary_flags"], "dict[str, int]")
    put("SUMMARY_NO_SPEED", m["summary_no_speed"])
    L.append("# op name -> (op byte, fields with their struct format), SPEC 6.")
    cmds = {n: (op, tuple((f, struct_of[t]) for f, t in fields)) for n, op, fields in m["commands"]}
    put("COMMANDS", cmds, "dict[str, tuple[int, tuple[tuple[str, str], ...]]]")
    L.append("")
    return "\n".join(L)


def ts_value(v: object) -> str:
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k if str(k).isidentifier() or isinstance(k, int) else json.dumps(k)}: {ts_value(x)}"
                                for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(ts_value(x) for x in v) + "]"
    return json.dumps(v)


def render_ts(m: dict) -> str:
    L = ["// GENERATED by shared/frame_spec/tools/gen_constants.py from shared/frame_spec/spec.json: do not edit.",
         "// Change spec.json and re-run the script; tests/conformance/run fails when this file differs.", ""]

    def put(name: str, value: object) -> None:
        L.append(f"export const {name} = {ts_value(value)} as const;")

    put("SPEC_VERSION", m["spec_version"])
    put("SPEC_VERSION_HIGHG", m["spec_version_highg"])
    put("GATT_UUIDS", m["gatt_uuids"])
    put("GATT_SHORT", m["gatt_short"])
    put("NAME_PREFIX", m["name_prefix"])
    put("TRANSPORT", m["transport"])
    put("FRAME_HEADER_BYTES", m["frame_header_bytes"])
    put("FRAME_TYPES", m["frame_types"])
    for key in ("header_body_bytes", "header_v2_body_bytes", "raw_prefix_bytes", "raw_sample_bytes",
                "raw_sample_bytes_with_mag", "trajectory_sample_bytes", "end_body_bytes", "highg_prefix_bytes",
                "highg_sample_bytes", "flag_has_mag", "flag_signed", "flag_end_anchored", "signature_frame_type",
                "signature_body_bytes",
                "hmac_bytes", "secret_bytes", "key_id_forget"):
        put(key.upper(), m[key])
    put("SENSOR_MODELS", m["sensor_models"])
    put("HIGHG_PARTS", m["highg_parts"])
    scales: dict = {}
    for mod, kind, r, v in m["sensor_scales"]:
        scales.setdefault(mod, {}).setdefault("gyro_scale_udps" if kind == "gyro" else "accel_scale_ng", {})[r] = v
    put("SENSOR_SCALES_BY_RANGE", scales)
    L.append("/** model -> [mag_range_uT, mag_scale_pT]; [0, 0] without a magnetometer. */")
    put("SENSOR_MAG", m["sensor_mag"])
    put("ERROR_CODES", m["error_codes"])
    put("STATUS_VERSION", m["status_version"])
    put("STATUS_BYTES_BY_VERSION", m["status_bytes_by_version"])
    put("STATUS_OFFSETS", m["status_offsets"])
    put("STATES", m["states"])
    put("RESULTS", m["results"])
    put("STATUS_IMUS", m["status_imus"])
    put("STATUS_HIGHG", m["status_highg"])
    put("FREE_HEAP_UNKNOWN", m["free_heap_unknown"])
    put("MODES", m["modes"])
    put("VAULT_FLAGS", m["vault_flags"])
    put("SUMMARY_VERSION", m["summary_version"])
    put("SUMMARY_BYTES", m["summary_bytes"])
    put("SUMMARY_OFFSETS", m["summary_offsets"])
    put("SUMMARY_FLAGS", m["summary_flags"])
    put("SUMMARY_NO_SPEED", m["summary_no_speed"])
    L.append("/** op name -> op byte and fields (name, type), SPEC 6. */")
    put("COMMANDS", {n: {"op": op, "fields": [[f, t] for f, t in fields]} for n, op, fields in m["commands"]})
    L.append("")
    return "\n".join(L)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare, write nothing, exit 1 on a difference")
    args = parser.parse_args()
    m = model(json.loads(SPEC.read_text()))
    outputs = {OUT_CPP: render_cpp(m), OUT_PY: render_py(m), OUT_TS: render_ts(m)}
    stale = [p for p, text in outputs.items() if not p.exists() or p.read_text() != text]
    if args.check:
        for p in stale:
            print(f"gen_constants: {p.relative_to(REPO)} differs from what spec.json gives; "
                  f"run python3 shared/frame_spec/tools/gen_constants.py", file=sys.stderr)
        if not stale:
            print(f"gen_constants: {len(outputs)} generated files match spec.json")
        return 1 if stale else 0
    for p in stale:
        p.write_text(outputs[p])
        print(f"wrote {p.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
