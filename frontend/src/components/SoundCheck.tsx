import { useEffect, useRef, useState } from 'react';
import { startCapture, type Capture } from '../audio/capture';
import { sharedAudioContext } from '../audio/context';
import { rmsFloat32 } from '../audio/level';
import { AudioBlockedError, Player } from '../audio/player';
import { TARGET_RATE } from '../audio/resampler';
import { testTone } from '../audio/tone';
import { audioContextOptions, MIC_PROBE_SAMPLES, probe, type MicProbe } from '../diagnostics';
import { LevelMeter } from './LevelMeter';

const context = () => sharedAudioContext(audioContextOptions());
const player = new Player({ context });

function message(error: unknown): string {
  return error instanceof Error ? `${error.name}: ${error.message}` : String(error);
}

function report(error: unknown): string {
  const text = message(error);
  probe?.errors.push(text);
  return text;
}

/**
 * Check the speakers and the microphone before teaching: play a tone at 11025 Hz (the rate
 * of the robot's voice) and show the level of the microphone as the robot will hear it.
 */
export function SoundCheck() {
  const [tone, setTone] = useState<string>('Not played yet.');
  const [toneLevel, setToneLevel] = useState(0);
  const [mic, setMic] = useState<Capture | null>(null);
  const [micText, setMicText] = useState<string>('Off.');
  const [micLevel, setMicLevel] = useState(0);
  const captureRef = useRef<Capture | null>(null);

  useEffect(() => () => captureRef.current?.stop(), []);

  const playTone = async () => {
    setTone('Playing…');
    let frame = 0;
    const scratch = new Float32Array(player.analyser.fftSize);
    const animate = () => {
      player.analyser.getFloatTimeDomainData(scratch);
      setToneLevel(rmsFloat32(scratch));
      frame = requestAnimationFrame(animate);
    };
    frame = requestAnimationFrame(animate);
    try {
      const result = await player.play(testTone({ sampleRate: TARGET_RATE }), TARGET_RATE);
      if (probe !== null) probe.tone = result;
      setTone(
        result.interrupted
          ? 'Stopped.'
          : `Played ${result.duration.toFixed(2)} s at ${result.sampleRate} Hz, peak level ${result.peakRms.toFixed(3)}.`,
      );
    } catch (error) {
      const text = report(error);
      setTone(error instanceof AudioBlockedError ? 'Sound is blocked: click the page, then try again.' : text);
    } finally {
      cancelAnimationFrame(frame);
      setToneLevel(0);
    }
  };

  const toggleMic = async () => {
    if (captureRef.current !== null) {
      captureRef.current.stop();
      captureRef.current = null;
      setMic(null);
      setMicLevel(0);
      setMicText('Off.');
      return;
    }
    setMicText('Opening the microphone…');
    try {
      const ctx = context();
      await player.unlock();
      let blocks = 0;
      const record: MicProbe | null = probe === null ? null : { contextRate: ctx.sampleRate, label: '', blocks: 0, samples: [], lastRms: 0 };
      if (probe !== null) probe.mic = record;
      const capture = await startCapture(ctx, {
        onBlock: (block) => {
          blocks += 1;
          if (record !== null) {
            record.blocks = blocks;
            for (let i = 0; i < block.length && record.samples.length < MIC_PROBE_SAMPLES; i++) record.samples.push(block[i]);
          }
          if (blocks % 4 === 0) setMicText(`The microphone works: the robot hears you (${((blocks * 1024) / TARGET_RATE).toFixed(0)} s so far).`);
        },
        onLevel: (rms) => {
          if (record !== null) record.lastRms = rms;
          setMicLevel(rms);
        },
        onError: (text) => setMicText(report(text)),
      });
      if (record !== null) record.label = capture.label;
      captureRef.current = capture;
      setMic(capture);
      setMicText(`Listening to “${capture.label || 'microphone'}”…`);
    } catch (error) {
      setMicText(`Microphone unavailable: ${report(error)}`);
    }
  };

  return (
    <section className="card" aria-labelledby="soundcheck-title">
      <h2 id="soundcheck-title">Sound check</h2>
      <div className="check-row">
        <button type="button" onClick={() => void playTone()} data-testid="play-tone">
          Play test tone
        </button>
        <LevelMeter rms={toneLevel} label="Speaker level" />
        <p className="check-text" data-testid="tone-result">
          {tone}
        </p>
      </div>
      <div className="check-row">
        <button type="button" onClick={() => void toggleMic()} data-testid="toggle-mic" aria-pressed={mic !== null}>
          {mic === null ? 'Test microphone' : 'Stop microphone'}
        </button>
        <LevelMeter rms={micLevel} label="Microphone level" />
        <p className="check-text" data-testid="mic-result">
          {micText}
        </p>
      </div>
    </section>
  );
}
