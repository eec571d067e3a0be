/** `default-model` → `DEFAULT_MODEL_TABLE`: the name a table's generated module exports. */
export function exportName(name: string): string;
/** The generated TypeScript module of one table, from its JSON text. */
export function generate(name: string, json: string): Promise<string>;
/** Every file scripts/tables.mjs derives from src/core/tables/*.json, with the contents it should have. */
export function derived(): Promise<{ file: string; contents: string }[]>;
