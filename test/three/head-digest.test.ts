// Pins the built-in head's output bit for bit: a SHA-256 of every mesh's geometry (positions, normals, index, every
// morph attribute), its material and its place in the scene graph, at detail 1 and 0.5, of the lights, and of the idle
// animation over ten seconds with fixed seeds. A change to the head's code that is meant to preserve behaviour (a
// refactor) must leave every digest here exactly as it is; a change meant to alter the head updates them on purpose.
import { createHash, type Hash } from 'node:crypto';
import { describe, expect, it } from 'vitest';
import type { BufferAttribute, Light, Mesh, MeshStandardMaterial, Object3D } from 'three';
import { createHead, createHeadLights, type LipSyncHead } from '../../src/three/index.js';

function addBytes(hash: Hash, view: ArrayBufferView): void {
  hash.update(new Uint8Array(view.buffer, view.byteOffset, view.byteLength));
}

function addNumbers(hash: Hash, values: readonly number[]): void {
  addBytes(hash, Float64Array.from(values));
}

function addAttribute(hash: Hash, label: string, attribute: BufferAttribute): void {
  const array = attribute.array as ArrayLike<number> & ArrayBufferView;
  hash.update(`${label}:${attribute.name}:${attribute.itemSize}:${String(attribute.normalized)}:`);
  hash.update(`${array.constructor.name}:${array.length}:`);
  addBytes(hash, array);
}

/** Where a node sits: its traversal number and the names from the root down. */
function pathOf(node: Object3D, number: number): string {
  const names: string[] = [];
  for (let at: Object3D | null = node; at; at = at.parent) names.unshift(at.name);
  return `${String(number).padStart(2, '0')} ${names.join('/')}`;
}

function addTransform(hash: Hash, node: Object3D): void {
  const { position, rotation, scale, quaternion } = node;
  hash.update(`${node.type}:${rotation.order}:${String(node.visible)}:${node.children.length}:`);
  addNumbers(hash, [position.x, position.y, position.z, rotation.x, rotation.y, rotation.z]);
  addNumbers(hash, [scale.x, scale.y, scale.z, quaternion.x, quaternion.y, quaternion.z, quaternion.w]);
}

/** One digest per node of the scene graph: meshes with their geometry and material, groups with their transform. */
function sceneDigests(root: Object3D): Record<string, string> {
  const digests: Record<string, string> = {};
  let number = 0;
  root.traverse((node) => {
    const hash = createHash('sha256');
    addTransform(hash, node);
    const mesh = node as Mesh;
    if (mesh.isMesh) {
      const geometry = mesh.geometry;
      for (const name of Object.keys(geometry.attributes).sort()) {
        addAttribute(hash, name, geometry.getAttribute(name) as BufferAttribute);
      }
      const index = geometry.getIndex();
      if (index) addAttribute(hash, 'index', index);
      hash.update(`relative:${String(geometry.morphTargetsRelative)}:`);
      const morphs = geometry.morphAttributes as Record<string, BufferAttribute[] | undefined>;
      for (const name of Object.keys(morphs).sort()) {
        for (const target of morphs[name] ?? []) addAttribute(hash, `morph.${name}`, target);
      }
      hash.update(JSON.stringify(mesh.morphTargetDictionary ?? null));
      addNumbers(hash, mesh.morphTargetInfluences ?? []);
      const material = mesh.material as MeshStandardMaterial;
      hash.update(`${material.type}:${material.side}:${String(material.transparent)}:`);
      addNumbers(hash, [material.color.r, material.color.g, material.color.b, material.roughness, material.metalness]);
      addNumbers(hash, [material.emissive.r, material.emissive.g, material.emissive.b, material.opacity]);
    }
    const light = node as Light;
    if (light.isLight) {
      addNumbers(hash, [light.color.r, light.color.g, light.color.b, light.intensity]);
      const ground = (light as Light & { groundColor?: { r: number; g: number; b: number } }).groundColor;
      if (ground) addNumbers(hash, [ground.r, ground.g, ground.b]);
    }
    digests[pathOf(node, number++)] = hash.digest('hex');
  });
  return digests;
}

/** A digest of every node's transform over `seconds` of idle life, frame by frame, with uneven and invalid steps. */
function idleDigest(head: LipSyncHead, seconds: number): string {
  const hash = createHash('sha256');
  const nodes: Object3D[] = [];
  head.root.traverse((node) => void nodes.push(node));
  const steps = [1 / 60, 1 / 60, 1 / 30, 0.004, 1 / 60, 0.25, Number.NaN, -1, 1 / 144, 1 / 60];
  let clock = 0;
  for (let frame = 0; clock < seconds; frame++) {
    const step = steps[frame % steps.length] as number;
    head.update(step);
    clock += Number.isFinite(step) ? Math.min(0.1, Math.max(0, step)) : 0;
    for (const node of nodes) addTransform(hash, node);
  }
  head.setEyesClosed(0.4);
  for (const node of nodes) addTransform(hash, node);
  head.idle = false;
  head.update(1 / 60);
  for (const node of nodes) addTransform(hash, node);
  return hash.digest('hex');
}

describe('built-in head, bit for bit', () => {
  it('builds the same meshes at detail 1', () => {
    const head = createHead();
    expect(sceneDigests(head.root)).toEqual(DETAIL_1);
    head.dispose();
  });

  it('builds the same meshes at detail 0.5, with other colours', () => {
    const head = createHead({
      detail: 0.5,
      colours: { skin: 0xc08a70, lips: '#a04050', hair: 'black', iris: '#335533' },
    });
    expect(sceneDigests(head.root)).toEqual(DETAIL_HALF);
    head.dispose();
  });

  it('makes the same lights', () => {
    expect(sceneDigests(createHeadLights())).toEqual(LIGHTS);
  });

  it('idles the same way for a seed', () => {
    const digests = [undefined, 7, -3].map((seed) => {
      const head = createHead(seed === undefined ? { detail: 0.25 } : { detail: 0.25, seed });
      const digest = idleDigest(head, 10);
      head.dispose();
      return digest;
    });
    expect(digests).toEqual(IDLE);
  });
});

// The digests of the head as built at commit d2c5738 (before src/three/head.ts was split).
const DETAIL_1: Record<string, string> = {
  '00 lipsync-live head': 'f3e63843bfa0fba0463efc393c2becbc3a85db75e952fd49dd592e68a1388679',
  '01 lipsync-live head/headPivot': '03831b4095841291a6d2b4a3abd36c9befa97c69d964971319e0b10f61fe2d7a',
  '02 lipsync-live head/headPivot/': 'ece2bb3a05ab78a1b6b0e32ed8c7c6616fa30527b849c439023d780d6b98709e',
  '03 lipsync-live head/headPivot//skin': 'f9da4cc0562b81ab0a201c64006098919772f8e9c79b30ae96b9553e92dd1c56',
  '04 lipsync-live head/headPivot//skinStill': '7dd747786c0a46bbffdb5e43de227339ea6422abd3398e350a7c04e4b15f3fb8',
  '05 lipsync-live head/headPivot//lips': '7995d10fb2ebc998ad2720c7f7aac5d1a4aa4ed8b08db519255dd62c067c19e2',
  '06 lipsync-live head/headPivot//teeth': '093726fa3cd5536d5a7e758f477e031152373f2504321f2f683a54b3f886569d',
  '07 lipsync-live head/headPivot//teethStill': 'c6618a91e58d2735c715022927329b006c064f0c759e378a34cc1219485b1e5e',
  '08 lipsync-live head/headPivot//tongue': '6b1d39ec0b2689cdc62608ed70aced6a8f4352822cc72563dc4a3c9cf74d3a37',
  '09 lipsync-live head/headPivot//mouthInterior': '83f22674201093581395a4e6be7f47651d26a90b67df42ab98d145cdd25db583',
  '10 lipsync-live head/headPivot//hair': '3768b2cb3125cf339f0b6c83282274597162bfd958e05ec5ff76588939084d45',
  '11 lipsync-live head/headPivot//browRight': 'ff416d7ab8a43dd556e69562110c7cacd1ffdba2409f49bfddc8842fc0466c07',
  '12 lipsync-live head/headPivot//earRight': 'e4c1be6c1018d317767ba6699ae9eefda07053ab16f4c57fbdaefcd6eac158db',
  '13 lipsync-live head/headPivot//eyeRight': 'b292743c93a05d1dd08a35db6f1ca22f7698ea29843ca3bced9bd83f0e5250b8',
  '14 lipsync-live head/headPivot//eyeRight/': 'dc037db18720f500bb6ffae96c5a1a21e5d657bac59fd530b98ac968a819d915',
  '15 lipsync-live head/headPivot//eyeRight//sclera':
    '3bd28cd75f62f5959125b2271b5e5c88674840ad581af2af0811dac107a7289b',
  '16 lipsync-live head/headPivot//eyeRight//iris': '3d75420ecccc64c3ae3849c60131d32dd07ed3f2941c7d68c9ebe56f7c928900',
  '17 lipsync-live head/headPivot//eyeRight//pupil': '7e1a8ff147051aab19731918f85257ac5ef4383312e4603bd555bba6f6895dbb',
  '18 lipsync-live head/headPivot//eyeRight/': '9f6cda8af1553492c3753013b4c465736255518d2324091d5f80a0258b926b96',
  '19 lipsync-live head/headPivot//eyeRight//eyelid':
    '29791da7b93fe266d77a5e1afe3278c9c321e473544415d86b4cdeab1f365640',
  '20 lipsync-live head/headPivot//eyeRight//lashes':
    '48eae8787d9e0187c25bd37ae041fa07bfaee3b8ff30441504ed82a01019e13c',
  '21 lipsync-live head/headPivot//browLeft': '53b918c105e82037a594828f0175948ff69495589aa85e3005420ac35ac99c19',
  '22 lipsync-live head/headPivot//earLeft': '62922d000492ad4cffa08fe587d11ed835aeae447935d614b225de247477bc20',
  '23 lipsync-live head/headPivot//eyeLeft': '6a60b71f2dc1e719ec48bf449cac754d59524d6eea0ffe438a023afe8cd80f82',
  '24 lipsync-live head/headPivot//eyeLeft/': 'dc037db18720f500bb6ffae96c5a1a21e5d657bac59fd530b98ac968a819d915',
  '25 lipsync-live head/headPivot//eyeLeft//sclera': '3bd28cd75f62f5959125b2271b5e5c88674840ad581af2af0811dac107a7289b',
  '26 lipsync-live head/headPivot//eyeLeft//iris': '3d75420ecccc64c3ae3849c60131d32dd07ed3f2941c7d68c9ebe56f7c928900',
  '27 lipsync-live head/headPivot//eyeLeft//pupil': '7e1a8ff147051aab19731918f85257ac5ef4383312e4603bd555bba6f6895dbb',
  '28 lipsync-live head/headPivot//eyeLeft/': '9f6cda8af1553492c3753013b4c465736255518d2324091d5f80a0258b926b96',
  '29 lipsync-live head/headPivot//eyeLeft//eyelid': '29791da7b93fe266d77a5e1afe3278c9c321e473544415d86b4cdeab1f365640',
  '30 lipsync-live head/headPivot//eyeLeft//lashes': '48eae8787d9e0187c25bd37ae041fa07bfaee3b8ff30441504ed82a01019e13c',
  '31 lipsync-live head/neck': 'fb48b220652f456753693f97f8904dcb82174f47f8eb2cc8476a73aef363aa96',
};
const DETAIL_HALF: Record<string, string> = {
  '00 lipsync-live head': 'f3e63843bfa0fba0463efc393c2becbc3a85db75e952fd49dd592e68a1388679',
  '01 lipsync-live head/headPivot': '03831b4095841291a6d2b4a3abd36c9befa97c69d964971319e0b10f61fe2d7a',
  '02 lipsync-live head/headPivot/': 'ece2bb3a05ab78a1b6b0e32ed8c7c6616fa30527b849c439023d780d6b98709e',
  '03 lipsync-live head/headPivot//skin': 'cdb597d34137f74edc56dc219dbfa893d45b8cee6c4fefa127e1e6cbdcf79f22',
  '04 lipsync-live head/headPivot//skinStill': 'd5c475db084ec16fe05d04b86b24f706dbc959b7c7c60661edc2784f5bc569af',
  '05 lipsync-live head/headPivot//lips': '0a8ecdeddb28a2c7d66bb55967a594091491881e70aa99792c40219efd4e2a89',
  '06 lipsync-live head/headPivot//teeth': '093726fa3cd5536d5a7e758f477e031152373f2504321f2f683a54b3f886569d',
  '07 lipsync-live head/headPivot//teethStill': 'c6618a91e58d2735c715022927329b006c064f0c759e378a34cc1219485b1e5e',
  '08 lipsync-live head/headPivot//tongue': '6b1d39ec0b2689cdc62608ed70aced6a8f4352822cc72563dc4a3c9cf74d3a37',
  '09 lipsync-live head/headPivot//mouthInterior': '83f22674201093581395a4e6be7f47651d26a90b67df42ab98d145cdd25db583',
  '10 lipsync-live head/headPivot//hair': '55d72ae6ae5dd0912e104467b95f9f0582303787af795150d9e8e95406f85eb0',
  '11 lipsync-live head/headPivot//browRight': 'c7f4dfde31c28c7654e93c10c67d35e6ed3cddb8e21478c35aaf1f24189a8713',
  '12 lipsync-live head/headPivot//earRight': 'cf0bd166206ed19f6ae47015d15d8d601469f804e649bedc685744646942e8a4',
  '13 lipsync-live head/headPivot//eyeRight': 'b292743c93a05d1dd08a35db6f1ca22f7698ea29843ca3bced9bd83f0e5250b8',
  '14 lipsync-live head/headPivot//eyeRight/': 'dc037db18720f500bb6ffae96c5a1a21e5d657bac59fd530b98ac968a819d915',
  '15 lipsync-live head/headPivot//eyeRight//sclera':
    '3bd28cd75f62f5959125b2271b5e5c88674840ad581af2af0811dac107a7289b',
  '16 lipsync-live head/headPivot//eyeRight//iris': '732b74ac7b20737c0ad85472009b5f9d7b05427ad77929ba39fcb8fd428dd60c',
  '17 lipsync-live head/headPivot//eyeRight//pupil': '7e1a8ff147051aab19731918f85257ac5ef4383312e4603bd555bba6f6895dbb',
  '18 lipsync-live head/headPivot//eyeRight/': '9f6cda8af1553492c3753013b4c465736255518d2324091d5f80a0258b926b96',
  '19 lipsync-live head/headPivot//eyeRight//eyelid':
    'b786fbd16d66da8f846bab9a74557e46fba1efe1f539b3fea5e8516b41452558',
  '20 lipsync-live head/headPivot//eyeRight//lashes':
    '877c7f7cfe85a459f44f87fde4a0869c4fdbe1a240e621d9b40a5193e2f8f69d',
  '21 lipsync-live head/headPivot//browLeft': '53e0996759d3d3054dec9054ff1675036e330cfc9aa5ac5237c9d52fec91d422',
  '22 lipsync-live head/headPivot//earLeft': '015fa87c59944bf53e70c263ba0fa91c2d22daf5b567c77ab045e44a04aa9398',
  '23 lipsync-live head/headPivot//eyeLeft': '6a60b71f2dc1e719ec48bf449cac754d59524d6eea0ffe438a023afe8cd80f82',
  '24 lipsync-live head/headPivot//eyeLeft/': 'dc037db18720f500bb6ffae96c5a1a21e5d657bac59fd530b98ac968a819d915',
  '25 lipsync-live head/headPivot//eyeLeft//sclera': '3bd28cd75f62f5959125b2271b5e5c88674840ad581af2af0811dac107a7289b',
  '26 lipsync-live head/headPivot//eyeLeft//iris': '732b74ac7b20737c0ad85472009b5f9d7b05427ad77929ba39fcb8fd428dd60c',
  '27 lipsync-live head/headPivot//eyeLeft//pupil': '7e1a8ff147051aab19731918f85257ac5ef4383312e4603bd555bba6f6895dbb',
  '28 lipsync-live head/headPivot//eyeLeft/': '9f6cda8af1553492c3753013b4c465736255518d2324091d5f80a0258b926b96',
  '29 lipsync-live head/headPivot//eyeLeft//eyelid': 'b786fbd16d66da8f846bab9a74557e46fba1efe1f539b3fea5e8516b41452558',
  '30 lipsync-live head/headPivot//eyeLeft//lashes': '877c7f7cfe85a459f44f87fde4a0869c4fdbe1a240e621d9b40a5193e2f8f69d',
  '31 lipsync-live head/neck': 'daad7d46fcf48d8816123591dea34cac5eaea2d1a0f927a8ff274339478c89d1',
};
const LIGHTS: Record<string, string> = {
  '00 lipsync-live head lights': '5b8c70628e96222d170162e5cbe103708f9fbd600c8c2350f4199969504bc49a',
  '01 lipsync-live head lights/': 'a96d0e5907cb5d0d0d24c3b3292df67b7a62e455d30eb66a9194b158014334b6',
  '02 lipsync-live head lights/': '3879ab92d17a0b8fe8b36af642cd9ae77fb58559d9c9d761cc602e8d2b8fe809',
  '03 lipsync-live head lights/': '3afb2dd5b1173e3559ed2175a211d2025cb3e36b6f605a6756c24b978589e1d5',
  '04 lipsync-live head lights/': '2e0a568b7695dbd723658344fd56a104ad6ce487329228a2eae0867b84a447f2',
};
const IDLE: string[] = [
  '90177272cda5e0e3a578d0de24310c5d7eb65978be7281afc2c86ba58f3b4713',
  '64148e2abf09f3174f72bf6bfc70c2184d3b14b54bf33989afc9348ed7711a83',
  '7afa898b68b5ee9aea6d3a8c5ca36a0654f68be62b427367705ea634c3d76134',
];
