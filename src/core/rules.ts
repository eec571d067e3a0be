/** The three blend-shape weights of the paper, each in [0, 1]. */
export interface LipWeights {
  /** Lip rounding and protrusion (the paper's "kiss" shape), /o/ /u/ /w/. */
  kiss: number;
  /** Lips pressed together (the paper's "lips closed"), driven by high-band energy: fricatives, /p b m/. */
  lipsClosed: number;
  /** Jaw / mouth opening (the paper's "mouth open"), all vowels. */
  mouthOpen: number;
}

/** Clamps a value to [0, 1]; NaN becomes 0. */
export function clamp01(value: number): number {
  return value > 1 ? 1 : value > 0 ? value : 0;
}

/**
 * The rules of Llorach et al. (2016), eqs. (7)–(9), as the authors coded them,
 * each clipped to [0, 1] after the multiplication:
 *
 * - kiss = (0.5 − E[2])·2, times 5·E[1] when E[1] < 0.2;
 * - lipsClosed = 3·E[3];
 * - mouthOpen = 0.8·(E[1] − E[3]).
 *
 * @param energies - Band energies E[0..3] (500–700, 700–3000 and 3000–6000 Hz bands at γ = 1 are E[1..3]).
 * @param out - The weights to write.
 * @returns `out`.
 */
export function paperRules(energies: ArrayLike<number>, out: LipWeights): LipWeights {
  const e1 = energies[1] as number;
  const e2 = energies[2] as number;
  const e3 = energies[3] as number;
  let kiss = (0.5 - e2) * 2;
  if (e1 < 0.2) kiss *= e1 * 5;
  out.kiss = clamp01(kiss);
  out.lipsClosed = clamp01(e3 * 3);
  out.mouthOpen = clamp01(e1 * 0.8 - e3 * 0.8);
  return out;
}
