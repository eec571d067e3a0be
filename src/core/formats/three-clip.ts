import { evaluateChannel, type RigChannelMapping, type RigWeights } from '../rigs.js';
import { fixed4, type Exporter } from './exporter.js';
import { frameTime, frameWeights, type LipTrack } from './track.js';

/** three.js `NormalAnimationBlendMode`. */
const NORMAL_BLEND_MODE = 2500;

/**
 * `three-clip`: the JSON of a three.js `AnimationClip` (as `AnimationClip.toJSON` writes it and
 * `AnimationClip.parse` reads it): one `number` track per rig channel named
 * `.morphTargetInfluences[<channel>]`, so an `AnimationMixer` on a mesh with morph targets of those
 * names plays it. Keyframes at every output frame (times in seconds, values in [0, 1], 4 decimals),
 * linear interpolation (three.js' default). The clip's name is the source's base name without extension.
 */
export const threeClipExporter: Exporter = {
  name: 'three-clip',
  extension: '.clip.json',
  description: 'three.js AnimationClip JSON (AnimationClip.parse) driving morphTargetInfluences',
  *export(track: LipTrack, context) {
    const names = Object.keys(context.rig);
    const mappings = names.map((name) => context.rig[name] as RigChannelMapping);
    const clipName = track.metadata.source.replace(/\.[^.]*$/, '');
    const times: string[] = new Array<string>(track.frameCount);
    for (let k = 0; k < track.frameCount; k++) times[k] = fixed4(frameTime(track, k));
    const timesText = times.join(',');
    yield `{"name":${JSON.stringify(clipName)},"duration":${fixed4(track.metadata.duration)},"blendMode":${NORMAL_BLEND_MODE},"tracks":[`;
    const weights: RigWeights = { kiss: 0, lipsClosed: 0, mouthOpen: 0 };
    for (let c = 0; c < names.length; c++) {
      const mapping = mappings[c] as RigChannelMapping;
      const values: string[] = new Array<string>(track.frameCount);
      for (let k = 0; k < track.frameCount; k++) {
        values[k] = fixed4(evaluateChannel(mapping, frameWeights(track, k, weights)));
      }
      const trackName = JSON.stringify(`.morphTargetInfluences[${names[c] as string}]`);
      yield `${c > 0 ? ',' : ''}\n{"name":${trackName},"type":"number","times":[${timesText}],"values":[${values.join(',')}]}`;
    }
    yield '\n]}\n';
  },
};
