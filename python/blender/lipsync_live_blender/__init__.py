"""lipsync-live for Blender: bakes speech-driven lip-sync keyframes onto a mesh's shape keys.

Panel: 3D Viewport > Sidebar (N) > Lip Sync. Pick a sound (a file, or a sound strip of the scene's
sequencer), a mesh with shape keys, a mapping (the paper's three shapes, ARKit, Oculus visemes,
VRM, or a channel per shape key), a preset, the three parameters and the vowel weights, then Bake. Keyframes land on
every scene frame the sound covers, at the scene's frame rate.

The analysis is the ``lipsync_live`` package (bundled in the add-on zip); this file only moves its
numbers into Blender.
"""

bl_info = {
    "name": "lipsync-live: bake lip-sync to shape keys",
    "author": "lipsync-live contributors",
    "version": (0, 1, 0),
    "blender": (3, 6, 0),
    "location": "3D Viewport > Sidebar > Lip Sync",
    "description": "Speech-driven lip-sync (Llorach et al. 2016) baked onto shape keys from a sound file or strip",
    "category": "Animation",
}

import os

import bpy
import numpy as np
from bpy.props import BoolProperty, CollectionProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

try:
    from .lipsync_live import bake as lipsync_bake
    from .lipsync_live import presets as lipsync_presets
    from .lipsync_live import wav as lipsync_wav
    from .lipsync_live.options import resolve_options
    from .lipsync_live.errors import LipSyncError
except ImportError:  # running from a checkout with the package installed in Blender's Python
    from lipsync_live import bake as lipsync_bake
    from lipsync_live import presets as lipsync_presets
    from lipsync_live import wav as lipsync_wav
    from lipsync_live.options import resolve_options
    from lipsync_live.errors import LipSyncError

MAPPINGS = [
    ("paper", "Paper (kiss, lipsClosed, mouthOpen)", "The three shapes of Llorach et al. 2016, matched by name"),
    ("arkit", "ARKit", "Apple ARKit mouth shapes (jawOpen, mouthPucker, ...), matched by name"),
    ("oculus", "Oculus visemes", "The 15 OVR LipSync visemes (viseme_aa, ...), matched by name"),
    ("vrm", "VRM", "VRM 1.0 mouth expressions (aa ih ou ee oh), matched by name"),
    ("custom", "Per shape key", "Choose the channel of every shape key in the list below"),
]
_CHANNEL_ITEMS = [(ident, label, "") for ident, label in lipsync_bake.channel_choices()]


_DEFAULTS = lipsync_presets.PRESETS[lipsync_presets.DEFAULT_PRESET]


def _preset_items(self, context):
    return [(name, name, f"The {name} preset") for name in lipsync_presets.PRESET_NAMES]


def _apply_preset(self, context):
    values = lipsync_presets.PRESETS[self.preset]
    self.sensitivity = values["sensitivity"]
    self.smoothness = values["smoothing"]
    # "auto" (the default model's estimate from the voice) is a switch; a number goes into the slider.
    self.vocal_tract_auto = values["vocalTract"] == "auto"
    if not self.vocal_tract_auto:
        self.vocal_tract = values["vocalTract"]
    self.vowels = resolve_options(preset=self.preset).vowels


def _is_mesh_with_shape_keys(self, obj):
    return obj.type == "MESH" and obj.data.shape_keys is not None


class LIPSYNC_PG_shape_key_channel(bpy.types.PropertyGroup):
    """One shape key and the channel it follows (the per-shape-key mapping)."""

    channel: EnumProperty(name="Channel", items=_CHANNEL_ITEMS, default=lipsync_bake.NO_CHANNEL)


class LIPSYNC_PG_settings(bpy.types.PropertyGroup):
    """The panel's settings, stored on the scene."""

    source: EnumProperty(
        name="Sound",
        items=[("FILE", "File", "A sound file on disk"), ("STRIP", "Sound strip", "A sound strip of the scene's sequencer")],
        default="FILE",
    )
    filepath: StringProperty(name="File", subtype="FILE_PATH", description="WAV (any PCM/float layout) or any format Blender plays")
    strip: StringProperty(name="Strip", description="Name of the scene's sound strip")
    target: PointerProperty(name="Mesh", type=bpy.types.Object, poll=_is_mesh_with_shape_keys)
    mapping: EnumProperty(name="Mapping", items=MAPPINGS, default="paper")
    channels: CollectionProperty(type=LIPSYNC_PG_shape_key_channel)
    channel_index: IntProperty()
    preset: EnumProperty(name="Preset", items=_preset_items, update=_apply_preset)
    sensitivity: FloatProperty(name="Sensitivity", description="Sensitivity δ (dimensionless, paper 0.5)", default=_DEFAULTS["sensitivity"], min=-10, max=10)
    smoothness: FloatProperty(name="Smoothness", description="Smoothing τ per analysis frame (paper 0.6)", default=_DEFAULTS["smoothing"], min=0, max=0.999)
    vocal_tract_auto: BoolProperty(name="Estimate vocal tract", description="Estimate the vocal-tract factor γ from the voice (default model only; default on)", default=_DEFAULTS["vocalTract"] == "auto")
    vocal_tract: FloatProperty(name="Vocal tract", description="Vocal-tract factor γ when not estimated (paper 1; about 0.8 for male voices)", default=1, min=0.5, max=2)
    vowels: BoolProperty(
        name="Vowel weights",
        description=(
            "Estimate the five vowel weights a i u e o, which drive the vowel shapes of the VRM, Oculus and ARKit"
            " mappings (default preset on, paper presets off; off: those shapes follow a fixed mix of the three"
            " weights). The three weights are the same either way"
        ),
        default=resolve_options(preset=lipsync_presets.DEFAULT_PRESET).vowels,
    )
    replace: BoolProperty(name="Replace existing keys", description="Remove the shape keys' previous animation first", default=True)
    progress: FloatProperty(name="Progress", description="Share of the last bake done, in percent", subtype="PERCENTAGE", min=0, max=100, default=0)


def _strips(scene):
    editor = scene.sequence_editor
    if editor is None:
        return []
    strips = getattr(editor, "strips_all", None) or getattr(editor, "sequences_all", [])
    return [strip for strip in strips if strip.type == "SOUND"]


def _read_sound(path):
    """(mono float32 samples, sample rate): WAV through lipsync_live's reader (the CLI's numbers), else Blender's aud."""
    if not os.path.isfile(path):
        raise LipSyncError(f"sound file not found: {path}")
    with open(path, "rb") as handle:
        is_wav = handle.read(4) in (b"RIFF", b"RIFX", b"RF64")
    if is_wav:
        try:
            return lipsync_wav.read_wav(path)
        except lipsync_wav.WavFormatError as error:
            raise LipSyncError(f"{os.path.basename(path)}: {error}") from None
    import aud

    try:
        sound = aud.Sound(path)
        data = np.asarray(sound.data(), dtype=np.float64)
        rate = sound.specs[0]
    except Exception as error:  # aud raises its own error types for undecodable files
        raise LipSyncError(f"{os.path.basename(path)}: Blender cannot decode this sound ({error})") from None
    mono = data.mean(axis=1) if data.ndim == 2 else data
    return mono.astype(np.float32), rate


def _fcurve(key, data_path):
    """The F-Curve of ``data_path`` on a shape-key datablock (slotted actions of Blender 4.4+, or action.fcurves)."""
    animation = key.animation_data
    action = animation.action
    fcurves = getattr(action, "fcurves", None)
    if fcurves is None or not hasattr(fcurves, "find"):
        from bpy_extras import anim_utils

        fcurves = anim_utils.action_get_channelbag_for_slot(action, animation.action_slot).fcurves
    return fcurves.find(data_path)


# Keys follow the analysis; Bezier overshoot between two keys would open the mouth wider than the voice did.
_LINEAR = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["LINEAR"].value


def _set_progress(context, settings, fraction):
    settings.progress = 100 * fraction
    context.window_manager.progress_update(fraction)


class LIPSYNC_OT_refresh_channels(bpy.types.Operator):
    """List the mesh's shape keys for the per-shape-key mapping, matched by name where possible."""

    bl_idname = "lipsync_live.refresh_channels"
    bl_label = "List shape keys"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        settings = context.scene.lipsync_live
        target = settings.target
        if target is None or target.data.shape_keys is None:
            self.report({"ERROR"}, "lipsync-live: pick a mesh with shape keys first")
            return {"CANCELLED"}
        keys = target.data.shape_keys
        names = [block.name for block in keys.key_blocks if block != keys.reference_key]
        previous = {item.name: item.channel for item in settings.channels}
        guesses = {}
        for rig in ("paper", "arkit", "oculus", "vrm"):
            for name, choice in lipsync_bake.match_shape_keys(names, rig).items():
                guesses.setdefault(name, choice)
        settings.channels.clear()
        for name in names:
            item = settings.channels.add()
            item.name = name
            item.channel = previous.get(name, guesses.get(name, lipsync_bake.NO_CHANNEL))
        return {"FINISHED"}


class LIPSYNC_OT_bake(bpy.types.Operator):
    """Analyse the sound and key the mesh's shape keys on every scene frame it covers."""

    bl_idname = "lipsync_live.bake"
    bl_label = "Bake lip-sync"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            count = self._bake(context)
        except LipSyncError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        finally:
            context.window_manager.progress_end()
        self.report({"INFO"}, f"lipsync-live: keyed {count} shape key(s)")
        return {"FINISHED"}

    def _bake(self, context):
        scene = context.scene
        settings = scene.lipsync_live
        target = settings.target
        if target is None or target.type != "MESH" or target.data.shape_keys is None:
            raise LipSyncError("pick a mesh with shape keys")
        if settings.source == "FILE":
            if not settings.filepath:
                raise LipSyncError("pick a sound file")
            path = bpy.path.abspath(settings.filepath)
            first_frame = scene.frame_start
        else:
            strip = next((s for s in _strips(scene) if s.name == settings.strip), None)
            if strip is None:
                raise LipSyncError(f'no sound strip named "{settings.strip}" in the scene')
            if strip.sound is None or strip.sound.packed_file is not None:
                raise LipSyncError(f'sound strip "{strip.name}" has a packed or missing sound: unpack it to a file first')
            path = bpy.path.abspath(strip.sound.filepath)
            first_frame = strip.frame_start
        keys = target.data.shape_keys
        names = [block.name for block in keys.key_blocks if block != keys.reference_key]
        if settings.mapping == "custom":
            assignments = {item.name: item.channel for item in settings.channels if item.name in names}
        else:
            assignments = lipsync_bake.match_shape_keys(names, settings.mapping)
        assignments = {name: choice for name, choice in assignments.items() if choice != lipsync_bake.NO_CHANNEL}
        if not assignments:
            raise LipSyncError(f"no shape key of {target.name} matches the {settings.mapping} mapping; use Per shape key")

        settings.progress = 0
        context.window_manager.progress_begin(0, 1)
        samples, rate = _read_sound(path)
        fps = lipsync_bake.scene_frame_rate(scene.render.fps, scene.render.fps_base)
        track = lipsync_bake.bake_track(
            samples,
            rate,
            fps,
            source=os.path.basename(path),
            progress=lambda fraction: _set_progress(context, settings, 0.8 * fraction),
            preset=settings.preset,
            sensitivity=settings.sensitivity,
            smoothing=settings.smoothness,
            vocal_tract="auto" if settings.vocal_tract_auto else settings.vocal_tract,
            vowels=settings.vowels,
        )
        curves = lipsync_bake.shape_key_curves(track, assignments)
        for done, (name, values) in enumerate(curves.items()):
            block = keys.key_blocks[name]
            data_path = f'key_blocks["{bpy.utils.escape_identifier(name)}"].value'
            if settings.replace and keys.animation_data and keys.animation_data.action:
                existing = _fcurve(keys, data_path)
                if existing is not None:
                    existing.keyframe_points.clear()
            block.value = float(values[0])
            block.keyframe_insert("value", frame=first_frame)
            fcurve = _fcurve(keys, data_path)
            fcurve.keyframe_points.clear()
            keep = lipsync_bake.decimate(values)
            points = lipsync_bake.keyframe_points(values, first_frame)
            points = points.reshape(-1, 2)[keep].reshape(-1)
            fcurve.keyframe_points.add(keep.shape[0])
            fcurve.keyframe_points.foreach_set("co", points)
            fcurve.keyframe_points.foreach_set("interpolation", [_LINEAR] * keep.shape[0])
            fcurve.update()
            _set_progress(context, settings, 0.8 + 0.2 * (done + 1) / len(curves))
        return len(curves)


class LIPSYNC_PT_panel(bpy.types.Panel):
    """3D Viewport > Sidebar > Lip Sync."""

    bl_label = "Lip Sync"
    bl_idname = "LIPSYNC_PT_panel"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Lip Sync"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.lipsync_live
        layout.prop(settings, "source", expand=True)
        if settings.source == "FILE":
            layout.prop(settings, "filepath")
        else:
            editor = context.scene.sequence_editor
            collection = "strips_all" if editor is not None and hasattr(editor, "strips_all") else "sequences_all"
            if editor is not None:
                layout.prop_search(settings, "strip", editor, collection)
            else:
                layout.label(text="The scene has no sequencer strips", icon="INFO")
        layout.prop(settings, "target")
        layout.prop(settings, "mapping")
        if settings.mapping == "custom":
            layout.operator(LIPSYNC_OT_refresh_channels.bl_idname, icon="FILE_REFRESH")
            for item in settings.channels:
                row = layout.row()
                row.label(text=item.name)
                row.prop(item, "channel", text="")
        column = layout.column(align=True)
        column.prop(settings, "preset")
        column.prop(settings, "sensitivity")
        column.prop(settings, "smoothness")
        if lipsync_presets.PRESETS[settings.preset]["model"] == "default":
            column.prop(settings, "vocal_tract_auto")
        row = column.row()
        row.active = not settings.vocal_tract_auto
        row.prop(settings, "vocal_tract")
        column.prop(settings, "vowels")
        layout.prop(settings, "replace")
        layout.operator(LIPSYNC_OT_bake.bl_idname, icon="SPEAKER")
        if settings.progress >= 100:
            layout.label(text="Baked", icon="CHECKMARK")


CLASSES = (LIPSYNC_PG_shape_key_channel, LIPSYNC_PG_settings, LIPSYNC_OT_refresh_channels, LIPSYNC_OT_bake, LIPSYNC_PT_panel)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.lipsync_live = PointerProperty(type=LIPSYNC_PG_settings)


def unregister():
    del bpy.types.Scene.lipsync_live
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
