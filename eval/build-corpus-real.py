#!/usr/bin/env python3
"""Builds eval/corpus-real, the committed sample of recorded speech, and wideband copies of telephone prompts.

eval/corpus-real has two parts:

* **Copies** of 15 redistributable items of the recorded development set (``--dev``, a folder in the
  corpus-real-dev format): audio, labels and metadata unchanged.
* **Wideband copies** (``en_astwb_*``) of the eight Allison Smith prompts among them. Debian ships the
  same Asterisk prompts as 16 kHz G.722 (``asterisk-core-sounds-en-g722``) beside the 8 kHz WAVs
  (``asterisk-core-sounds-en-wav``): one studio voice at two bandwidths. The G.722 file is decoded
  with ffmpeg; it must hold twice the 8 kHz item's samples (a decoder's tail of up to 4 samples is
  cut or padded) and line up with it (the cross-correlation of its 0-4 kHz part with the 8 kHz file
  peaks within 1 ms). The WAV is written with a plain header, so its bytes do not depend on ffmpeg's
  version. The labels are
  aligned again on the 16 kHz audio (pocketsphinx 5.1.1, the aligner of the 8 kHz labels): an
  8 kHz file has no /s f/ noise above 4 kHz, so its labels start a word-initial /s/ up to 140 ms
  late. The new times are put on the 8 kHz item's phone rows, whose lexical phone and viseme class
  (columns 4 and 5) are kept; the two must have the same number of phones.

``--all-wideband`` writes the wideband copy of every English Allison prompt of ``--dev`` into
``--out`` instead (a development set; nothing of it is committed): ``npm run eval -- --corpus OUT``.

Needs: ffmpeg (Debian package), pocketsphinx 5.1.1 (PyPI), and the G.722 prompts: extracted from the
Debian package by ``apt-get download`` into a temporary folder, or ``--sounds DIR`` (the folder that
holds ``en_US_f_Allison/``). Python standard library otherwise.

Usage:
  python3 eval/build-corpus-real.py --dev ../shared/eval/corpus-real-dev
  python3 eval/build-corpus-real.py --dev ../shared/eval/corpus-real-dev --all-wideband --out /tmp/crd-wb
"""

import argparse
import array
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile
import wave

HERE = os.path.dirname(os.path.abspath(__file__))
COMMITTED = os.path.join(HERE, 'corpus-real')

# The items of the development set copied unchanged (their licences allow redistribution; the podcast
# items' source states no terms).
COPIED_IDS = [
    'en_astdev_dictate_playback_mode', 'en_astdev_vm_password', 'en_astdev_vm_savedto',
    'en_astdev_one_moment_please', 'en_astdev_dictate_playback', 'en_astdev_vm_saved',
    'en_astdev_telephone_number', 'en_astdev_im_sorry', 'en_pscards_001', 'en_pscards_002', 'en_pscards_003',
    'en_pscards_004', 'en_pscards_005', 'en_pssomething', 'en_cv_22058266',
]
G722_PACKAGE = 'asterisk-core-sounds-en-g722'
# G.722 codes 16 kHz audio.
G722_RATE = 16000
G722_VERSION = '1.6.1-1'
# Largest offset between the G.722 decode and the 8 kHz WAV that the labels may be carried across, in s.
MAX_OFFSET_S = 0.001
# Largest difference in length between the decode and twice the 8 kHz file that is trimmed or padded, in samples.
MAX_TAIL_SAMPLES = 4


class BuildError(Exception):
    """A check failed: the message says which item and why."""


def read_wav(path):
    """Mono 16-bit PCM samples (array 'h') and the sample rate."""
    with wave.open(path) as w:
        if w.getnchannels() != 1 or w.getsampwidth() != 2:
            raise BuildError(f'{path}: not mono 16-bit PCM')
        samples = array.array('h')
        samples.frombytes(w.readframes(w.getnframes()))
        if sys.byteorder != 'little':
            samples.byteswap()
        return samples, w.getframerate()


def write_wav(path, samples, rate):
    """Writes mono 16-bit PCM (a plain header: the bytes depend on the samples alone, not on the decoder's version)."""
    frames = array.array('h', samples)
    if sys.byteorder != 'little':
        frames.byteswap()
    with wave.open(path, 'wb') as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(frames.tobytes())


def decode_g722(path):
    """The samples of a G.722 file at 16 kHz (array 'h'), from ffmpeg's decoder."""
    if not shutil.which('ffmpeg'):
        raise BuildError('ffmpeg is missing (it decodes G.722): apt-get install ffmpeg')
    raw = subprocess.run(['ffmpeg', '-v', 'error', '-f', 'g722', '-i', path, '-f', 's16le', '-ar', str(G722_RATE), '-'],
                         check=True, stdout=subprocess.PIPE).stdout
    samples = array.array('h')
    samples.frombytes(raw)
    if sys.byteorder != 'little':
        samples.byteswap()
    return samples


def read_lab(path):
    return [line.rstrip('\n').split('\t') for line in open(path, encoding='utf-8') if line.strip()]


def offset_seconds(wideband, narrow):
    """Offset of the 16 kHz decode against the 8 kHz file: the lag (±2 ms) where the correlation of the decode's
    pairwise means (a crude 0-4 kHz half-rate copy) with the 8 kHz samples is largest in magnitude (G.722 inverts
    some files' polarity)."""
    half = [(wideband[2 * n] + wideband[2 * n + 1]) / 2 for n in range(len(wideband) // 2)]
    n = min(len(half), len(narrow))
    best_lag, best = 0, -1.0
    for lag in range(-16, 17):
        total = 0.0
        for k in range(max(0, -lag), min(n, n - lag)):
            total += half[k + lag] * narrow[k]
        if abs(total) > best:
            best_lag, best = lag, abs(total)
    return best_lag / 8000


def g722_sounds(args, workdir):
    """The folder holding en_US_f_Allison/ with the .g722 prompts."""
    if args.sounds:
        return args.sounds
    subprocess.run(['apt-get', 'download', f'{G722_PACKAGE}={G722_VERSION}'], cwd=workdir, check=True,
                   stdout=subprocess.DEVNULL)
    deb = glob.glob(os.path.join(workdir, f'{G722_PACKAGE}_*.deb'))[0]
    subprocess.run(['dpkg-deb', '-x', deb, os.path.join(workdir, 'x')], check=True)
    return os.path.join(workdir, 'x/usr/share/asterisk/sounds')


def aligned_phones(samples, rate, words):
    """pocketsphinx's phone alignment of the samples to their words: (phone, start s, end s), pauses left out."""
    try:
        from pocketsphinx import Decoder  # imported here: --help and the copies need no pocketsphinx
    except ImportError as error:
        raise BuildError(f'the aligner is missing ({error}): pip install pocketsphinx==5.1.1') from None

    decoder = Decoder(samprate=rate, bestpath=False, loglevel='FATAL')
    decoder.set_align_text(' '.join(words))
    raw = samples.tobytes()
    decoder.start_utt()
    decoder.process_raw(raw, full_utt=True)
    decoder.end_utt()
    decoder.set_alignment()
    decoder.start_utt()
    decoder.process_raw(raw, full_utt=True)
    decoder.end_utt()
    phones = []
    for word in decoder.get_alignment():
        for phone in word:
            if phone.name != 'SIL':
                phones.append((phone.name, phone.start / 100, (phone.start + phone.duration) / 100))
    return phones


def wideband_copy(dev, item, sounds, out):
    """Decodes, checks, re-aligns and writes one prompt's wideband copy; returns its corpus.json entry."""
    source_path = item['source'].split(': ', 1)[1].split(' (')[0]
    g722 = os.path.join(sounds, source_path.split('/sounds/', 1)[1].replace('.wav', '.g722'))
    if not os.path.exists(g722):
        raise BuildError(f'{item["id"]}: {g722} not found')
    new_id = item['id'].replace('en_astdev_', 'en_astwb_')
    wideband = decode_g722(g722)
    rate = G722_RATE
    narrow, narrow_rate = read_wav(os.path.join(dev, item['id'] + '.wav'))
    # A decoder's tail may add or drop a sample or two (a few files here); more would not be the same recording.
    if narrow_rate != 8000 or abs(len(wideband) - 2 * len(narrow)) > MAX_TAIL_SAMPLES:
        raise BuildError(f'{new_id}: {len(wideband)} samples at {rate} Hz against {len(narrow)} at {narrow_rate} Hz')
    wideband = wideband[: 2 * len(narrow)]
    wideband.extend([0] * (2 * len(narrow) - len(wideband)))
    offset = offset_seconds(wideband, narrow)
    if abs(offset) > MAX_OFFSET_S:
        raise BuildError(f'{new_id}: the decode is {offset * 1000:.1f} ms off the 8 kHz file')
    words = [row[2] for row in read_lab(os.path.join(dev, item['id'] + '.words')) if not row[2].startswith('<')]
    rows = read_lab(os.path.join(dev, item['id'] + '.lab'))
    speech_rows = [row for row in rows if row[2] != 'SIL']
    phones = aligned_phones(wideband, rate, words)
    if len(phones) != len(speech_rows):
        raise BuildError(f'{new_id}: {len(phones)} aligned phones against {len(speech_rows)} labelled')
    duration = len(wideband) / rate
    lab, at, moved = [], 0.0, []
    for (_, start, end), row in zip(phones, speech_rows):
        if start > at + 1e-6:
            lab.append([at, start, 'SIL', 'sil', 'sil'])
        lab.append([start, end, row[2], row[3], row[4]])
        moved.append(abs(start - float(row[0])))
        at = end
    if duration > at + 1e-6:
        lab.append([at, duration, 'SIL', 'sil', 'sil'])
    else:
        lab[-1][1] = duration
    write_wav(os.path.join(out, new_id + '.wav'), wideband, rate)
    with open(os.path.join(out, new_id + '.lab'), 'w', encoding='utf-8') as f:
        for start, end, *names in lab:
            f.write(f'{start:.4f}\t{end:.4f}\t' + '\t'.join(names) + '\n')
    entry = dict(item)
    entry.update(
        id=new_id,
        voice='asterisk-allison-g722',
        sr=rate,
        dur_s=round(duration, 4),
        n_phones=len(lab),
        channel='studio recording, G.722 wideband, 16 kHz',
        source=f'Debian {G722_PACKAGE} {G722_VERSION}: {source_path.replace(".wav", ".g722")}, decoded by ffmpeg '
        f'(the same recording as {item["id"]}, {offset * 1000:+.2f} ms from it)',
        label_source='pocketsphinx 5.1.1 forced alignment on the 16 kHz decode, put on the rows of '
        f'{item["id"]} (eval/build-corpus-real.py)',
        label_reliability='pocketsphinx 5.1.1 forced alignment of the published prompt text on clean 16 kHz speech',
        aligned_at_sr=rate,
        license=item['license'].replace('audio unmodified', 'audio decoded from G.722'),
        onsets_moved_from_8k_labels_ms={
            'median': round(1000 * sorted(moved)[len(moved) // 2], 1),
            'max': round(1000 * max(moved), 1),
        },
    )
    entry.pop('label_checks', None)
    return entry


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--dev', required=True, help='the recorded development set (corpus-real-dev format)')
    parser.add_argument('--out', default=COMMITTED, help=f'output folder (default {COMMITTED})')
    parser.add_argument('--sounds', help='folder holding en_US_f_Allison/*.g722 (default: from the Debian package)')
    parser.add_argument('--all-wideband', action='store_true',
                        help='write the wideband copy of every English Allison prompt of --dev, nothing else')
    args = parser.parse_args()
    try:
        dev_items = {item['id']: item for item in json.load(open(os.path.join(args.dev, 'corpus.json')))}
        os.makedirs(args.out, exist_ok=True)
        entries = []
        with tempfile.TemporaryDirectory() as workdir:
            os.chmod(workdir, 0o755)  # apt-get download runs as _apt where it can
            sounds = g722_sounds(args, workdir)
            if args.all_wideband:
                prompts = [i for i, item in dev_items.items() if item['voice'] == 'asterisk-allison']
            else:
                for item_id in COPIED_IDS:
                    for ext in ('.wav', '.lab'):
                        shutil.copy(os.path.join(args.dev, item_id + ext), os.path.join(args.out, item_id + ext))
                    entry = dict(dev_items[item_id])
                    entry['set'] = 'corpus-real'
                    entries.append(entry)
                prompts = [i for i in COPIED_IDS if dev_items[i]['voice'] == 'asterisk-allison']
            for item_id in prompts:
                entry = wideband_copy(args.dev, dev_items[item_id], sounds, args.out)
                entry['set'] = 'corpus-real' if not args.all_wideband else 'corpus-real-dev wideband copies'
                entries.append(entry)
                print(f'{entry["id"]}: onsets moved from the 8 kHz labels by a median '
                      f'{entry["onsets_moved_from_8k_labels_ms"]["median"]} ms, at most '
                      f'{entry["onsets_moved_from_8k_labels_ms"]["max"]} ms', file=sys.stderr)
        with open(os.path.join(args.out, 'corpus.json'), 'w', encoding='utf-8') as f:
            json.dump(entries, f, indent=1, ensure_ascii=False)
        shutil.copy(os.path.join(args.dev, 'visemes.json'), os.path.join(args.out, 'visemes.json'))
        total = sum(entry['dur_s'] for entry in entries)
        print(f'{len(entries)} items, {total:.1f} s in {args.out}', file=sys.stderr)
    except (BuildError, OSError, KeyError, subprocess.CalledProcessError) as error:
        sys.exit(f'build-corpus-real: {error}')


if __name__ == '__main__':
    main()
