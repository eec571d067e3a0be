"""Runs inside a Python that has ``bpy`` (Blender as a module): installs the add-on zip the real way,
bakes three scenes headless and prints what Blender holds afterwards as one JSON line.

Usage: python blender_session.py ADDON_ZIP SPEECH_WAV
"""

import json
import sys

import bpy

zip_path, speech = sys.argv[1], sys.argv[2]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="lipsync_live_blender")
results = {"addon_enabled": "lipsync_live_blender" in bpy.context.preferences.addons}


def mesh_with_keys(name, key_names):
    bpy.ops.mesh.primitive_cube_add()
    obj = bpy.context.active_object
    obj.name = name
    obj.shape_key_add(name="Basis")
    for key in key_names:
        obj.shape_key_add(name=key)
    return obj


def keyframes(obj):
    keys = obj.data.shape_keys
    out = {}
    if keys.animation_data is None or keys.animation_data.action is None:
        return out
    for block in keys.key_blocks:
        if block == keys.reference_key:
            continue
        path = f'key_blocks["{block.name}"].value'
        from lipsync_live_blender import _fcurve

        curve = _fcurve(keys, path)
        if curve is not None:
            out[block.name] = {
                "points": [[p.co[0], p.co[1]] for p in curve.keyframe_points],
                "interpolation": sorted({p.interpolation for p in curve.keyframe_points}),
                "evaluated": [curve.evaluate(float(f)) for f in range(1, 106)],
            }
    return out


def run(label, operator):
    try:
        results[label + "_result"] = sorted(operator())
    except RuntimeError as error:  # an operator that reports an error raises in background mode
        results[label + "_result"] = ["ERROR", str(error).strip()]


scene = bpy.context.scene
settings = scene.lipsync_live

# 1. File source, paper mapping, 24 fps.
scene.render.fps = 24
scene.frame_start = 1
paper = mesh_with_keys("PaperHead", ["kiss", "lipsClosed", "mouthOpen", "blink"])
settings.source = "FILE"
settings.filepath = speech
settings.target = paper
settings.mapping = "paper"
settings.preset = "paper"
run("paper", bpy.ops.lipsync_live.bake)
results["paper_keys"] = keyframes(paper)
results["paper_progress"] = settings.progress

# 2. Sound strip source at frame 10, ARKit mapping, 30 fps, paper-male preset with a custom smoothness.
scene.render.fps = 30
arkit = mesh_with_keys("ArkitHead", ["jawOpen", "mouthPucker", "mouthClose", "eyeBlinkLeft"])
editor = scene.sequence_editor_create()
strips = editor.strips if hasattr(editor, "strips") else editor.sequences
strips.new_sound("voice", speech, 1, 10)
settings.source = "STRIP"
settings.strip = "voice"
settings.target = arkit
settings.mapping = "arkit"
settings.preset = "paper-male"
settings.smoothness = 0.3
results["preset_applied"] = [settings.sensitivity, settings.vocal_tract, settings.vocal_tract_auto]
run("arkit", bpy.ops.lipsync_live.bake)
results["arkit_keys"] = keyframes(arkit)

# 3. Per-shape-key mapping: names that match nothing, chosen by hand.
scene.render.fps = 25
custom = mesh_with_keys("CustomHead", ["Jaw", "Lips", "Unused"])
settings.source = "FILE"
settings.target = custom
settings.mapping = "custom"
settings.preset = "paper"
bpy.ops.lipsync_live.refresh_channels()
results["custom_listed"] = [[item.name, item.channel] for item in settings.channels]
settings.channels["Jaw"].channel = "vrm:aa"
settings.channels["Lips"].channel = "paper:lipsClosed"
run("custom", bpy.ops.lipsync_live.bake)
results["custom_keys"] = keyframes(custom)

# 4. A mesh whose keys match no channel of the chosen mapping: a clear error, no keys.
nothing = mesh_with_keys("NoMatch", ["Smile"])
settings.target = nothing
settings.mapping = "paper"
run("nomatch", bpy.ops.lipsync_live.bake)
results["nomatch_keys"] = keyframes(nothing)

# 5. Baking again replaces the old keys instead of adding to them.
scene.render.fps = 24
settings.target = paper
settings.mapping = "paper"
run("rebake", bpy.ops.lipsync_live.bake)
results["rebake_keys"] = keyframes(paper)
# 6. The default preset (the project's own model) at 24 fps.
settings.preset = "default"
results["default_values"] = [settings.sensitivity, settings.smoothness, settings.vocal_tract_auto]
run("default", bpy.ops.lipsync_live.bake)
results["default_keys"] = keyframes(paper)
# 7. A FLAC (written by Blender's own audio library) is decoded by Blender, not by the WAV reader.
import os
import tempfile

import aud

flac = os.path.join(tempfile.mkdtemp(), "speech.flac")
aud.Sound(speech).write(flac, rate=22050, channels=aud.CHANNELS_MONO, format=aud.FORMAT_S16, container=aud.CONTAINER_FLAC, codec=aud.CODEC_FLAC)
settings.preset = "paper"
settings.filepath = flac
run("flac", bpy.ops.lipsync_live.bake)
results["flac_keys"] = keyframes(paper)
settings.filepath = speech
# 8. The vowel weights (issue 14): the preset sets them (paper off, default on), the switch opts the paper preset in.
scene.render.fps = 24
vrm = mesh_with_keys("VrmHead", ["aa", "ih", "ou", "ee", "oh"])
settings.target = vrm
settings.mapping = "vrm"
settings.preset = "default"
results["vowels_default"] = settings.vowels
settings.preset = "paper"
results["vowels_paper"] = settings.vowels
run("vrm_fallback", bpy.ops.lipsync_live.bake)
results["vrm_fallback_keys"] = keyframes(vrm)
settings.vowels = True
run("vrm_vowels", bpy.ops.lipsync_live.bake)
results["vrm_vowels_keys"] = keyframes(vrm)
results["panel_registered"] = hasattr(bpy.types, "LIPSYNC_PT_panel")
print("RESULTS " + json.dumps(results))
