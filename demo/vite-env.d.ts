// Vite's `?worker&url` import: the URL of a file bundled as a worker entry (here the AudioWorklet processor).
declare module '*?worker&url' {
  const url: string;
  export default url;
}
