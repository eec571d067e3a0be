#!/usr/bin/env python3
"""Builds a phone-labelled speech corpus for the lip-sync evaluation from text.

Every item is a mono 16-bit WAV plus a .lab file (start, end, phone, source phone, viseme class),
and the folder gets corpus.json (item metadata) and visemes.json (the project's viseme table).
The phone times come from the synthesizer itself, so they are exact with respect to what it rendered:

* Festival voices: the utterance's segment end times (``utt.save.segs``); the last end is pinned
  to the WAV end.
* MBROLA voices: espeak-ng writes the phones and their durations (``--pho``), MBROLA renders exactly
  those durations; starts are the cumulative sum, the last end is pinned to the WAV end. Any MBROLA
  warning rejects the item.

Only freely redistributable voices may be written into the committed corpus folder (eval/corpus);
restricted ones (MBROLA databases, Festival's non-commercial Spanish voice) are built on demand into
a git-ignored folder. Python standard library only; needs the Debian packages named in VOICES.

Usage:
  python3 eval/build-corpus.py                          # rebuilds eval/corpus (free Festival voices)
  python3 eval/build-corpus.py --voices us1,us2,es2,el --out eval/.corpus-local
  python3 eval/build-corpus.py --list                   # voices, packages, licences
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import wave

HERE = os.path.dirname(os.path.abspath(__file__))
COMMITTED_CORPUS = os.path.join(HERE, 'corpus')
VISEMES_PATH = os.path.join(HERE, 'visemes.json')
SENTENCES_PATH = os.path.join(HERE, 'sentences.json')

# MBROLA files get at least this much silence at each end, in milliseconds.
MBROLA_EDGE_SILENCE_MS = 300

VOICES = {
    'fslt': dict(engine='festival', lang='en', sex='F', festival_voice='voice_cmu_us_slt_arctic_hts',
                 phoneset='festival-radio', package='festvox-us-slt-hts', free=True,
                 licence='EST-2003 / BSD-3-clause (CMU, NITECH): free to use and redistribute'),
    'fkal': dict(engine='festival', lang='en', sex='M', festival_voice='voice_kal_diphone',
                 phoneset='festival-radio', package='festvox-kallpc16k', free=True,
                 licence='Black & Lenzo 1998, permission to use and distribute without restriction'),
    'fked': dict(engine='festival', lang='en', sex='M', festival_voice='voice_ked_diphone',
                 phoneset='festival-radio', package='festvox-kdlpc16k', free=True,
                 licence='CSTR Edinburgh 1997, permission to use and distribute without restriction'),
    'frab': dict(engine='festival', lang='en', sex='M', festival_voice='voice_rab_diphone',
                 phoneset='festival-mrpa', package='festvox-rablpc16k (Debian non-free section)', free=True,
                 licence='CSTR Edinburgh 1996-97, permission to use and distribute without restriction'),
    'fel': dict(engine='festival', lang='es', sex='M', festival_voice='voice_el_diphone',
                phoneset='festival-el', package='festvox-ellpc11k (Debian non-free section)', free=False,
                licence='CSTR Edinburgh: research, educational and individual use only, no commercial use'),
    'us1': dict(engine='mbrola', lang='en', sex='F', espeak_voice='mb-us1', database='us1', rate=160,
                phoneset='mbrola-sampa', package='mbrola mbrola-us1 (contrib / non-free)', free=False,
                licence='MBROLA database licence: synthesis with MBROLA only, no sale, no redistribution in products'),
    'us2': dict(engine='mbrola', lang='en', sex='M', espeak_voice='mb-us2', database='us2', rate=160,
                phoneset='mbrola-sampa', package='mbrola mbrola-us2 (contrib / non-free)', free=False,
                licence='MBROLA database licence (see us1)'),
    'es2': dict(engine='mbrola', lang='es', sex='M', espeak_voice='mb-es2', database='es2', rate=150,
                phoneset='mbrola-sampa', package='mbrola mbrola-es2 (contrib / non-free)', free=False,
                licence='MBROLA database licence (see us1)'),
    'es3': dict(engine='mbrola', lang='es', sex='F', espeak_voice='mb-es3', database='es3', rate=150,
                phoneset='mbrola-sampa', package='mbrola mbrola-es3 (contrib / non-free)', free=False,
                licence='MBROLA database licence (see us1)'),
}

# espeak-ng 1.51 leaves some Spanish phoneme names untranslated in its MBROLA output; MBROLA
# stops on them. These are the unstressed variants of plain vowels.
ESPEAK_MBROLA_SPANISH_REPAIR = {'e/': 'e', 'o/': 'o', 'a/': 'a', 'i/': 'i', 'u/': 'u'}


class BuildError(Exception):
    """A reason to reject one item or the whole build, printed without a stack trace."""


def run(command, stdin=None):
    result = subprocess.run(command, input=stdin, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f'{command[0]} failed ({result.returncode}): {result.stderr.strip()[:300]}')
    return result


def wav_info(path):
    with wave.open(path, 'rb') as handle:
        if handle.getnchannels() != 1 or handle.getsampwidth() != 2:
            raise BuildError(f'{path}: expected mono 16-bit PCM')
        return handle.getframerate(), handle.getnframes()


def scheme_string(text):
    return '"' + text.replace('\\', '\\\\').replace('"', '\\"') + '"'


def synth_festival(voice, text, wav_path, workdir):
    segs_path = os.path.join(workdir, 'x.segs')
    script = os.path.join(workdir, 'x.scm')
    with open(script, 'w', encoding='utf-8') as handle:
        handle.write(f'({voice["festival_voice"]})\n'
                     f"(set! u (eval (list 'Utterance 'Text {scheme_string(text)})))\n"
                     '(utt.synth u)\n'
                     f"(utt.save.wave u {scheme_string(wav_path)} 'riff)\n"
                     f'(utt.save.segs u {scheme_string(segs_path)})\n')
    run(['festival', '-b', script])
    ends = []
    with open(segs_path, encoding='utf-8') as handle:
        body = handle.read().split('#', 1)[1]
    for line in body.strip().splitlines():
        end, _, phone = line.split()
        ends.append((float(end), phone))
    if not ends:
        raise BuildError('Festival wrote no segments')
    intervals = []
    start = 0.0
    for end, phone in ends:
        intervals.append([start, end, phone, phone])
        start = end
    return intervals


def read_pho(text):
    phones = []
    for line in text.splitlines():
        fields = line.split()
        if not fields or line.startswith(';'):
            continue
        phones.append([fields[0], int(fields[1]), fields[2:]])
    return phones


def synth_mbrola(voice, text, wav_path, workdir):
    database = f'/usr/share/mbrola/{voice["database"]}/{voice["database"]}'
    if not os.path.exists(database):
        raise BuildError(f'MBROLA database {database} missing: apt-get install {voice["package"]}')
    pho = read_pho(run(['espeak-ng', '-q', '--pho', '-s', str(voice['rate']), '-v', voice['espeak_voice'],
                        text]).stdout)
    source = [p[0] for p in pho]
    if voice['lang'] == 'es':
        for entry in pho:
            entry[0] = ESPEAK_MBROLA_SPANISH_REPAIR.get(entry[0], entry[0])
    if not pho or pho[0][0] != '_':
        pho.insert(0, ['_', 0, []])
        source.insert(0, '_')
    if pho[-1][0] != '_':
        pho.append(['_', 0, []])
        source.append('_')
    pho[0][1] = max(pho[0][1], MBROLA_EDGE_SILENCE_MS)
    pho[-1][1] = max(pho[-1][1], MBROLA_EDGE_SILENCE_MS)
    pho_path = os.path.join(workdir, 'x.pho')
    with open(pho_path, 'w', encoding='utf-8') as handle:
        for phone, duration, pitch in pho:
            handle.write(' '.join([phone, str(duration), *pitch]) + '\n')
    result = run(['mbrola', database, pho_path, wav_path])
    warnings = (result.stderr + result.stdout).strip()
    if warnings:
        raise BuildError(f'MBROLA warned: {warnings[:200]}')
    intervals = []
    start_ms = 0
    for (phone, duration, _), source_phone in zip(pho, source):
        if duration <= 0:
            continue
        intervals.append([start_ms / 1000, (start_ms + duration) / 1000, phone, source_phone])
        start_ms += duration
    return intervals


def build_item(item_id, voice_name, voice, text, out_dir, visemes):
    classes = visemes['phonesets'][voice['phoneset']]['classes']
    wav_path = os.path.join(out_dir, item_id + '.wav')
    with tempfile.TemporaryDirectory() as workdir:
        synth = synth_festival if voice['engine'] == 'festival' else synth_mbrola
        intervals = synth(voice, text, wav_path, workdir)
    rate, frames = wav_info(wav_path)
    duration = frames / rate
    drift_ms = (duration - intervals[-1][1]) * 1000
    intervals[-1][1] = duration
    if intervals[-1][0] >= duration:
        raise BuildError(f'labels run past the WAV end by {-drift_ms:.1f} ms')
    lines = []
    for start, end, phone, source_phone in intervals:
        if phone not in classes:
            raise BuildError(f'phone "{phone}" has no viseme class in phone set {voice["phoneset"]}')
        lines.append(f'{start:.4f}\t{end:.4f}\t{phone}\t{source_phone}\t{classes[phone]}')
    with open(os.path.join(out_dir, item_id + '.lab'), 'w', encoding='utf-8') as handle:
        handle.write('\n'.join(lines) + '\n')
    return {
        'id': item_id, 'text': text, 'lang': voice['lang'], 'sex': voice['sex'], 'voice': voice_name,
        'engine_db': voice.get('database', 'festival'),
        'synth': voice.get('festival_voice', voice.get('espeak_voice')),
        'sr': rate, 'dur_s': round(duration, 4), 'n_phones': len(intervals),
        'label_vs_wav_drift_ms': round(drift_ms, 2), 'phoneset': voice['phoneset'], 'variant': 'orig',
        'redistributable': voice['free'],
    }


def main():
    parser = argparse.ArgumentParser(description='Builds a phone-labelled lip-sync evaluation corpus.')
    parser.add_argument('--voices', default='fslt,fkal,frab',
                        help='comma-separated voice names (default: fslt,fkal,frab); see --list')
    parser.add_argument('--out', default=COMMITTED_CORPUS, help='output folder (default: eval/corpus)')
    parser.add_argument('--set', default='project', help='value of the "set" field (default: project)')
    parser.add_argument('--list', action='store_true', help='print the voices and exit')
    args = parser.parse_args()
    if args.list:
        for name, voice in VOICES.items():
            print(f'{name}\t{voice["lang"]}\t{voice["sex"]}\t{voice["package"]}\t'
                  f'{"free" if voice["free"] else "restricted"}: {voice["licence"]}')
        return 0
    names = [n for n in args.voices.split(',') if n]
    unknown = [n for n in names if n not in VOICES]
    if unknown:
        raise BuildError(f'unknown voice(s) {", ".join(unknown)} (known: {", ".join(VOICES)})')
    out_dir = os.path.abspath(args.out)
    restricted = [n for n in names if not VOICES[n]['free']]
    if restricted and out_dir == COMMITTED_CORPUS:
        raise BuildError(f'voice(s) {", ".join(restricted)} may not be redistributed: '
                         'write them to a git-ignored folder such as eval/.corpus-local')
    with open(VISEMES_PATH, encoding='utf-8') as handle:
        visemes = json.load(handle)
    with open(SENTENCES_PATH, encoding='utf-8') as handle:
        sentences = json.load(handle)
    os.makedirs(out_dir, exist_ok=True)
    items = []
    rejected = 0
    for name in names:
        voice = VOICES[name]
        for number, text in enumerate(sentences[voice['lang']], start=1):
            item_id = f'{voice["lang"]}_{name}_{number:02d}'
            try:
                item = build_item(item_id, name, voice, text, out_dir, visemes)
            except BuildError as error:
                rejected += 1
                for suffix in ('.wav', '.lab'):
                    path = os.path.join(out_dir, item_id + suffix)
                    if os.path.exists(path):
                        os.remove(path)
                print(f'build-corpus: rejected {item_id}: {error}', file=sys.stderr)
                continue
            item['set'] = args.set
            items.append(item)
            print(f'build-corpus: {item_id} {item["dur_s"]:.2f} s', file=sys.stderr)
    with open(os.path.join(out_dir, 'corpus.json'), 'w', encoding='utf-8') as handle:
        json.dump(items, handle, indent=1, ensure_ascii=False)
        handle.write('\n')
    shutil.copyfile(VISEMES_PATH, os.path.join(out_dir, 'visemes.json'))
    total = sum(item['dur_s'] for item in items)
    print(f'build-corpus: {len(items)} items, {total:.1f} s, {rejected} rejected -> {out_dir}', file=sys.stderr)
    return 0 if items else 1


if __name__ == '__main__':
    try:
        sys.exit(main())
    except (BuildError, OSError) as error:
        print(f'lipsync-live: build-corpus: {error}', file=sys.stderr)
        sys.exit(1)
