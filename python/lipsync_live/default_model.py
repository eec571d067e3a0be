"""The project's own model (preset ``default``), mirroring ``src/core/default-model.ts``.

A noise-floor-tracked, self-normalising version of the paper's band-energy idea. Per frame, on a
16 ms Hann window: band powers in dB (jaw / F1 region, a low and a high band for rounding, a
fricative band, two F1 bands, a voicing band); a noise floor per band that falls at once and rises
slowly and a running speech peak that rises at once and decays slowly; a soft speech gate; the
three weights from level and balances (kiss: the rounding balance above a running reference, the median of the
voice's vowel nuclei tracked by sign steps, plus the LPC formants' lowering; the jaw weight: two band balances and
the vowel stage's openness; a reverberation closure); attack/release smoothing in audio time. With gamma ``'auto'``
(the default preset's) the vowel frames feed :class:`~lipsync_live.vocal_tract.VocalTractEstimator` and
the band edges follow its estimate; a number for gamma fixes them.

The spectra of all frames of a block are computed at once with numpy; the floors, peaks and
smoothing, which carry from frame to frame, run frame by frame in plain floats in the TypeScript
order of operations. The band powers are computed for a chunk of frames at a time and again from the
frame after the estimated gamma moved the band edges.
"""

from __future__ import annotations

import math

import numpy as np

from .jsmath import js_max, js_min, js_round
from .options import ResolvedOptions
from .tables_data import load_table
from .vocal_tract import FormantSpacing, VocalTractEstimator
from .vowels import VOWEL_TUNING, FormantTracker, VowelEstimator

#: The constants of the model, in physical units, each documented in ``src/core/tables/default-model.json``
#: (the file ``DEFAULT_MODEL_TUNING`` in TypeScript is read from; the package carries a copy).
DEFAULT_MODEL_TUNING = load_table("default-model")

POWER_EPSILON = 1e-14
#: Frames whose band powers are computed at once (again from the next frame when gamma moves the bands).
BAND_CHUNK_FRAMES = 64


def _clamp01(value: float) -> float:
    # JavaScript's clamp01: NaN becomes 0.
    return 1.0 if value > 1 else (value if value > 0 else 0.0)


def _next_power_of_two(value: int) -> int:
    size = 32
    while size < value:
        size *= 2
    return size


class DefaultModel:
    """The ``default`` model's state; it must see the frames in order.

    Args:
        options: Resolved engine options.
        sample_rate: Sample rate in Hz.
        hop_seconds: Hop between frames in seconds.
    """

    def __init__(self, options: ResolvedOptions, sample_rate: float, hop_seconds: float) -> None:
        tuning = DEFAULT_MODEL_TUNING
        self.sample_rate = sample_rate
        #: Samples of history the model reads per frame (16 ms).
        self.history_length = max(16, js_round((sample_rate * tuning["windowMs"]) / 1000))
        #: Transform length (window zero-padded to a power of two).
        self.fft_size = _next_power_of_two(self.history_length)
        n = np.arange(self.history_length, dtype=np.float64)
        self.window = 0.5 - 0.5 * np.cos((2 * np.pi * (n + 0.5)) / self.history_length)
        self.bands = [0] * 14
        self.gamma = 1.0
        self.auto_gamma = False
        #: Reads the formant spacing of a frame from its power spectrum (used with gamma ``'auto'``).
        self.formant_spacing = FormantSpacing(sample_rate / self.fft_size, self.fft_size >> 1)
        #: The running estimate of gamma (used with gamma ``'auto'``).
        self.vocal_tract = VocalTractEstimator()
        self.measured_seconds = 0.0
        self.since_measured = 0.0
        self.speech_floor = 0.0
        self.fricative_floor = 0.0
        self.peak = 0.0
        self.open_peak = 0.0
        self.voice_peak = 0.0
        #: Voicing has been heard since the gate last dropped below ``voicedOnsetGate`` (a pause).
        self.voiced_onset = False
        self.last_gate = 0.0
        self._last_speech_db = math.nan
        self._steepest_fall = float(tuning["roomFallStartDb"])
        self._recent_jaw = [0.0]
        self._recent_jaw_next = 0
        self._recent_jaw_count = 0
        self.frames_seen = 0
        self.saw_digital_silence = False
        self.primed = False
        self.smooth_open = 0.0
        self.smooth_kiss = 0.0
        self.smooth_closed = 0.0
        #: The voice's reference rounding balance in dB (the median of its vowel nuclei, tracked by sign steps).
        self.round_reference = float(tuning["roundReferenceDb"])
        #: The formants of the speech frames (the kiss's rounding score and the vowel stage read them).
        self.formants = FormantTracker(sample_rate, self.fft_size)
        # Whether the tracker's full reader is configured as formant_spacing (10 kHz and up).
        wide = self.formants.wide_reader
        self._spacing_from_tracker = (
            wide.order == self.formant_spacing.order and wide.top_bin == self.formant_spacing.top_bin
        )
        self._kiss_formant_reference_db = [20 * math.log10(hz) for hz in tuning["kissFormantReferenceHz"]]
        #: The vowel stage: its mix feeds the jaw weight whatever the option; the option only decides the output.
        self.vowel_stage = VowelEstimator(sample_rate, self.fft_size, self.formants)
        self.vowels_out = False
        self.update(options, sample_rate, hop_seconds)

    def update(self, options: ResolvedOptions, sample_rate: float, hop_seconds: float) -> None:
        """Applies delta (a level trim: 0.5 neutral, 0.1 = 3 dB), tau (release time, as the paper's tau at 60 frames/s)
        and gamma (the band scale, or ``'auto'`` to follow the voice's estimated vocal-tract factor; switching to
        ``'auto'`` keeps what has been heard)."""
        tuning = DEFAULT_MODEL_TUNING
        self.hop_seconds = hop_seconds
        self.trim_db = (options.sensitivity - 0.5) * 30
        self.with_spectrum = options.include_spectrum
        release_s = -1 / 60 / math.log(options.smoothing) if options.smoothing > 0 else 0
        attack_s = release_s * tuning["attackRatio"]
        self.release_rate = 1 - math.exp(-hop_seconds / release_s) if release_s > 0 else 1
        self.attack_rate = 1 - math.exp(-hop_seconds / attack_s) if attack_s > 0 else 1
        self.auto_gamma = options.vocal_tract == "auto"
        self.formants.set_hop(hop_seconds)
        self.vowels_out = bool(options.vowels)
        # The jaw-band levels of the frames within closureDipWindowMs, the newest included.
        recent = max(1, js_round(tuning["closureDipWindowMs"] / 1000 / hop_seconds)) + 1
        if recent != len(self._recent_jaw):
            self._recent_jaw = [0.0] * recent
            self._recent_jaw_next = self._recent_jaw_count = 0
        self.vowel_stage.set_rates(hop_seconds, self.attack_rate, self.release_rate)
        self._set_gamma(self.vocal_tract.gamma if self.auto_gamma else options.vocal_tract)

    def _set_gamma(self, gamma: float) -> None:
        tuning = DEFAULT_MODEL_TUNING
        self.gamma = gamma
        bin_hz = self.sample_rate / self.fft_size
        last = self.fft_size >> 1

        def to_bin(hz):
            return min(last, max(1, js_round(hz / bin_hz)))

        names = ("openBand", "lowBand", "highBand", "fricativeBand", "f1LowBand", "f1HighBand")
        for i, name in enumerate(names):
            low, high = tuning[name]
            self.bands[2 * i] = to_bin(low * self.gamma)
            self.bands[2 * i + 1] = max(to_bin(high * self.gamma), self.bands[2 * i] + 1)
        self.bands[12] = to_bin(tuning["speechBand"][0])
        self.bands[13] = to_bin(tuning["speechBand"][1])

    def reset(self) -> None:
        """Forgets floors, peaks, smoothing and the voice's estimated gamma."""
        self.measured_seconds = 0.0
        self.since_measured = 0.0
        self.vocal_tract.reset()
        if self.auto_gamma:
            self._set_gamma(self.vocal_tract.gamma)
        self.primed = False
        self.round_reference = float(DEFAULT_MODEL_TUNING["roundReferenceDb"])
        self.frames_seen = 0
        self.saw_digital_silence = False
        self.voiced_onset = False
        self.smooth_open = self.smooth_kiss = self.smooth_closed = 0.0
        self._last_speech_db = math.nan
        self._steepest_fall = float(DEFAULT_MODEL_TUNING["roomFallStartDb"])
        self._recent_jaw_next = self._recent_jaw_count = 0
        self.formants.reset()
        self.vowel_stage.reset()

    def power_spectra(self, blocks: np.ndarray) -> np.ndarray:
        """(frames, fft_size / 2) power spectra |2X[k]/L|^2 of (frames, history_length) blocks, the spectrum
        every band and the formant spacing are read from (L = window length)."""
        blocks = np.asarray(blocks, dtype=np.float64)
        blocks = np.where(np.isfinite(blocks), blocks, 0.0) * self.window
        spectrum = np.fft.rfft(blocks, n=self.fft_size, axis=-1)[..., : self.fft_size >> 1]
        re = spectrum.real
        im = spectrum.imag
        return (re * re + im * im) * (4 / (self.history_length * self.history_length))

    def _band_powers(self, power: np.ndarray) -> np.ndarray:
        """(frames, 7) band powers in dB with the trim: open, low, high, fricative, f1 low, f1 high, speech."""
        bins = power.shape[-1]
        b = self.bands
        pairs = [(b[0], b[1]), (b[2], b[3]), (b[4], b[5]), (b[6], b[7]), (b[8], b[9]), (b[10], b[11]), (b[12], b[13])]
        out = np.empty((power.shape[0], len(pairs)))
        for column, (low, high) in enumerate(pairs):
            if high > bins:
                # A band wholly above Nyquist reads past the spectrum in TypeScript and turns NaN there too.
                out[:, column] = math.nan
                continue
            total = np.cumsum(power[:, low:high], axis=-1)[:, -1]
            out[:, column] = 10 * np.log10(total + POWER_EPSILON) + self.trim_db
        return out

    def _room_closure(self, speech_db: float, open_db: float, previous_gate: float, dt: float) -> float:
        """The closure a reverberant room hides (1 = none, towards 0 = close the mouth), as ``roomClosure`` in
        TypeScript: the steepest fall of the speech band heard in speech (dB per 10 ms, a slowly decaying peak) says
        how reverberant the input is; the more it is, the more a fall of the jaw band below its maximum of the last
        ``closureDipWindowMs`` closes the mouth (a room's tail would hold it open through a /b/)."""
        t = DEFAULT_MODEL_TUNING
        if not math.isnan(self._last_speech_db) and previous_gate >= t["roomFallGate"]:
            fall = ((self._last_speech_db - speech_db) * 0.01) / dt
            self._steepest_fall = js_max(fall, self._steepest_fall - t["roomFallDecayDbPerS"] * dt)
        self._last_speech_db = speech_db
        recent = self._recent_jaw
        recent[self._recent_jaw_next] = open_db
        self._recent_jaw_next = (self._recent_jaw_next + 1) % len(recent)
        self._recent_jaw_count = min(len(recent), self._recent_jaw_count + 1)
        highest = -math.inf
        for i in range(self._recent_jaw_count):
            highest = js_max(highest, recent[i])
        reverberant = _clamp01((t["roomDryFallDb"] - self._steepest_fall) / (t["roomDryFallDb"] - t["roomWetFallDb"]))
        dip = _clamp01(1 + (open_db - highest + t["closureDipStartDb"]) / t["closureDipSpanDb"])
        return 1 - reverberant * (1 - dip)

    def _follow(self, previous: float, target: float) -> float:
        return previous + (target - previous) * (self.attack_rate if target > previous else self.release_rate)

    def stages(self, blocks: np.ndarray) -> dict:
        """Runs (frames, history_length) blocks in order; returns ``weights`` (frames, 3), ``energies``
        (frames, 6: speech SNR dB, jaw level dB below peak, rounding dB, fricative balance dB, gate, gamma),
        ``vowels`` (frames, 5: a i u e o, or None when the option ``vowels`` is off)
        and ``processed`` (frames, fft_size / 2 power spectrum in dB, without the trim)."""
        t = DEFAULT_MODEL_TUNING
        power = self.power_spectra(blocks)
        count = power.shape[0]
        weights = np.empty((count, 3))
        energies = np.empty((count, 6))
        vowels = np.empty((count, 5)) if self.vowels_out else None
        level_gain = VOWEL_TUNING["levelGain"]
        dt = self.hop_seconds
        powers: list = []
        computed_from = computed_to = 0
        for index in range(count):
            if index >= computed_to:
                computed_from, computed_to = index, min(count, index + BAND_CHUNK_FRAMES)
                powers = self._band_powers(power[computed_from:computed_to]).tolist()
            open_db, low_db, high_db, fricative_db, f1_low_db, f1_high_db, speech_db = powers[index - computed_from]
            f1_balance = f1_high_db - f1_low_db
            self.frames_seen += 1
            filled = self.frames_seen * dt * self.sample_rate >= self.history_length
            has_signal = filled and speech_db > t["digitalSilenceDb"] + self.trim_db
            if filled and not has_signal:
                self.saw_digital_silence = True
            if has_signal and not self.primed:
                self.peak = js_max(speech_db, t["initialPeakDb"] + self.trim_db)
                self.open_peak = self.peak - (speech_db - open_db)
                self.voice_peak = self.peak - (speech_db - low_db)
                # Audio that starts in digital silence (a file, a TTS voice) begins with speech, not with the
                # room's noise: its floors start where the relative gate starts, below the peak.
                below = self.peak - t["relativeGateDb"] - speech_db if self.saw_digital_silence else 0
                self.speech_floor = speech_db + js_min(0, below)
                self.fricative_floor = fricative_db + js_min(0, below)
                self.primed = True
            gate = 0.0
            if has_signal:
                decay = t["peakDecayDbPerS"] * self.last_gate + t["silentPeakDecayDbPerS"] * (1 - self.last_gate)
                self.peak = js_max(speech_db, self.peak - decay * dt)
                rise = t["floorRiseDbPerS"] * dt
                self.speech_floor = js_max(js_min(speech_db, self.speech_floor + rise), self.peak - t["maxRangeDb"])
                self.fricative_floor = js_min(fricative_db, self.fricative_floor + rise)
                over_floor = _clamp01((speech_db - self.speech_floor - t["gateLowDb"]) / (t["gateHighDb"] - t["gateLowDb"]))
                below_peak = _clamp01((speech_db - self.peak + t["relativeGateDb"]) / t["relativeGateSpanDb"])
                gate = js_min(over_floor, below_peak)
                self.open_peak = js_max(open_db, self.open_peak - t["peakDecayDbPerS"] * dt * gate)
                self.voice_peak = js_max(low_db, self.voice_peak - t["peakDecayDbPerS"] * dt * gate)
            previous_gate = self.last_gate
            self.last_gate = gate

            open_level = _clamp01((open_db - self.open_peak + t["openRangeDb"]) / t["openRangeDb"])
            # Rounding lowers F2 and F3: energy leaves 2.4-3 kHz while the F1 region keeps it. The voice's (and the
            # microphone's) spectral tilt shifts the balance of every vowel alike: the running reference takes it away.
            rounding = low_db - high_db
            # Rounding also lowers the formants themselves: the frame's LPC formants, divided by gamma, add how far
            # each is below a neutral vowel's, in dB, weighted (F2 most); a frame without formants adds nothing.
            formant_lowering = 0.0
            if self.formants.measure(power[index], gate):
                f = self.formants.formants
                for n, weight in enumerate(t["kissFormantWeights"]):
                    level_db = 20 * math.log10(f[n] / self.gamma)
                    formant_lowering += weight * (self._kiss_formant_reference_db[n] - level_db)
            voiced_vowel = _clamp01(open_level * t["kissLevelGain"]) if t["kissLevelGain"] > 0 else 1
            # An open back vowel (/a/ of "hot") balances like a rounded one; its high F1 tells it apart.
            low_f1 = 1 - _clamp01((f1_balance - t["kissF1StartDb"]) / t["kissF1SpanDb"])
            rounding_score = rounding - self.round_reference + formant_lowering
            kiss_target = (
                _clamp01((rounding_score - t["roundStartDb"]) / t["roundSpanDb"]) * gate * voiced_vowel * low_f1
            )
            vowel_nucleus = gate >= t["vowelGate"] and open_level >= t["vowelLevel"]
            # The reference walks towards the median balance of the voice's vowel nuclei (most of them unrounded), but
            # never above where it starts: a bright microphone lowers every vowel's balance (which would hide every
            # kiss), while the median rises with the rounded vowels heard and with a dark voice.
            if vowel_nucleus:
                step = (1 if rounding > self.round_reference else -1) * t["roundAdaptDbPerS"] * dt
                self.round_reference = min(t["roundReferenceDb"], self.round_reference + step)

            self.since_measured += dt
            settled = self.measured_seconds >= t["gammaSettleSeconds"]
            interval = t["gammaSettledIntervalMs"] / 1000
            # Every vowel frame until 1 s of them gave formants, then one per settled interval (the margin keeps a
            # hop that divides the interval from slipping to the next frame by rounding).
            due = not settled or self.since_measured >= interval - 1e-9
            if self.auto_gamma and due and vowel_nucleus:
                self.since_measured = 0.0
                # A vowel nucleus is a speech frame, so the tracker has read it already; its full reader's spacing
                # is this reader's whenever the two are alike.
                read = self.formants.wide_spacing if self._spacing_from_tracker else None
                spacing = read if read is not None else self.formant_spacing.measure(power[index])
                if math.isfinite(spacing):
                    self.measured_seconds += dt
                # Once settled, one measured frame stands for the whole interval, so the median weighs the voice
                # as before.
                self.vocal_tract.add_spacing(spacing, js_max(dt, interval) if settled else dt)
                estimate = self.vocal_tract.gamma
                # The new bands apply from the next frame on; small steps are not worth moving the bin edges for.
                if abs(estimate - self.gamma) >= t["gammaStep"]:
                    self._set_gamma(estimate)
                    computed_to = index + 1

            # The vowels split the voiced level, which saturates early: a close /i u/ is as much a vowel as an /a/.
            vowel_weights = self.vowel_stage.analyse(
                power[index],
                self.gamma,
                (rounding_score - t["roundStartDb"]) / t["roundSpanDb"],
                _clamp01(open_level * level_gain) * gate,
                gate,
            )

            # The mean of two balances that tell an open vowel: a high F1 and most of the voice in the jaw band.
            f1_weight = t["f1Floor"] + (1 - t["f1Floor"]) * _clamp01((f1_balance - t["f1StartDb"]) / t["f1SpanDb"])
            band_weight = t["f1Floor"] + (1 - t["f1Floor"]) * _clamp01(
                (open_db - speech_db - t["jawBalanceStartDb"]) / t["jawBalanceSpanDb"]
            )
            # Which vowel it is (the vowel stage's mix: formants over gamma and the rounding) tells /e/ from /i/ and
            # /o/ from /a/, where the bands differ little: its openness makes up part of the weight.
            share = t["vowelJawShare"]
            jaw_weight = share * self.vowel_stage.mean_over(t["vowelJawOpenness"]) + (1 - share) * (
                (f1_weight + band_weight) / 2
            )
            # A voiceless onset (a word-initial /s/, a breath) has its noise in the jaw band but little at 0.3-0.9 kHz:
            # after a pause the mouth waits for that band to be near its running peak and a fair share of the speech
            # band; once it was, voiceless consonants inside words keep their jaw until the gate closes again.
            if gate < t["voicedOnsetGate"]:
                self.voiced_onset = False
            voiced_level = js_min(
                _clamp01((low_db - self.voice_peak - t["voicedLevelStartDb"]) / t["voicedLevelSpanDb"]),
                _clamp01((low_db - speech_db - t["voicedBalanceStartDb"]) / t["voicedBalanceSpanDb"]),
            )
            if voiced_level >= 1:
                self.voiced_onset = True
            voiced = 1 if self.voiced_onset else voiced_level
            voiced_target = (
                open_level * gate * jaw_weight * voiced * self._room_closure(speech_db, open_db, previous_gate, dt)
            )

            fricative_gate = (
                _clamp01((fricative_db - self.fricative_floor - t["gateLowDb"]) / (t["gateHighDb"] - t["gateLowDb"]))
                if has_signal
                else 0.0
            )
            fricative_balance = fricative_db - open_db
            closed_target = (
                _clamp01((fricative_balance - t["fricativeStartDb"]) / t["fricativeSpanDb"]) * fricative_gate * gate
            )
            # A sibilant or a stop's burst keeps the teeth a little apart while its energy leaves the jaw level near 0.
            open_target = js_max(voiced_target, t["fricativeJawFloor"] * closed_target)

            self.smooth_open = self._follow(self.smooth_open, open_target)
            self.smooth_kiss = self._follow(self.smooth_kiss, kiss_target)
            self.smooth_closed = self._follow(self.smooth_closed, closed_target)
            weights[index] = (_clamp01(self.smooth_kiss), _clamp01(self.smooth_closed), _clamp01(self.smooth_open))
            if vowels is not None:
                vowels[index] = vowel_weights
            energies[index] = (
                speech_db - self.speech_floor if has_signal else 0.0,
                open_db - self.open_peak,
                rounding,
                fricative_balance,
                gate,
                self.gamma,
            )
        result = {"weights": weights, "energies": energies, "vowels": vowels}
        if self.with_spectrum:
            result["processed"] = 10 * np.log10(power + POWER_EPSILON)
        return result
