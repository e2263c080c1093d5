"""Tiny random Grounding DINO, OWLv2 and BLIP-2, saved with `save_pretrained` to a folder, so the
tests load them through the same `from_pretrained(..., local_files_only=True)` code users run.
Tokenizers are built from a small vocabulary here: nothing downloads."""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

WORDS = ["green", "blue", "pink", "disk", "wooden", "stick", "question", "describe", "this", "answer", "a", "the"]


def tf() -> Any:
    """transformers, untyped: its configs take their fields as keyword arguments mypy cannot see."""
    return importlib.import_module("transformers")


def bert_tokenizer() -> Any:
    BertTokenizer = tf().BertTokenizer  # noqa: N806

    vocab = {t: i for i, t in enumerate(["[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", ".", "?", ":", *WORDS])}
    return BertTokenizer(vocab=vocab)


def clip_tokenizer() -> Any:
    CLIPTokenizer = tf().CLIPTokenizer  # noqa: N806

    # As in CLIP's own vocabulary: id 0 is an ordinary token (OWL masks out queries that start
    # with id 0) and the end token has the largest id (CLIP pools the text at the largest id).
    vocab = {"!": 0, "<|startoftext|>": 1}
    for c in "abcdefghijklmnopqrstuvwxyz.?:":
        vocab[c] = len(vocab)
        vocab[c + "</w>"] = len(vocab)
    vocab["<|endoftext|>"] = len(vocab)
    return CLIPTokenizer(vocab=vocab, merges=[])


def save_grounding_dino(folder: Path) -> Path:
    import torch

    t = tf()

    torch.manual_seed(0)
    tok = bert_tokenizer()
    swin = t.SwinConfig(
        window_size=7,
        embed_dim=8,
        depths=[1, 1, 1, 1],
        num_heads=[1, 1, 1, 1],
        image_size=64,
        out_features=["stage2", "stage3", "stage4"],
        out_indices=[2, 3, 4],
    )
    text = {
        "model_type": "bert",
        "hidden_size": 8,
        "num_hidden_layers": 1,
        "num_attention_heads": 2,
        "intermediate_size": 8,
        "max_position_embeddings": 64,
        "vocab_size": tok.vocab_size,
    }
    config = t.GroundingDinoConfig(
        d_model=32,  # GroupNorm in the input projections takes 32 groups
        encoder_layers=1,
        decoder_layers=2,  # with one, transformers finds no box heads to tie and refuses
        encoder_attention_heads=4,
        decoder_attention_heads=4,
        encoder_ffn_dim=8,
        decoder_ffn_dim=8,
        num_queries=20,
        num_feature_levels=4,
        encoder_n_points=2,
        decoder_n_points=2,
        use_timm_backbone=False,
        backbone_config=swin,
        max_text_len=32,
        text_config=text,
    )
    t.GroundingDinoForObjectDetection(config).eval().save_pretrained(folder)
    images = t.GroundingDinoImageProcessor(size={"shortest_edge": 96, "longest_edge": 160})
    t.GroundingDinoProcessor(image_processor=images, tokenizer=tok).save_pretrained(folder)
    return folder


def save_owlv2(folder: Path) -> Path:
    import torch

    t = tf()

    torch.manual_seed(0)
    tok = clip_tokenizer()
    config = t.Owlv2Config(
        text_config={
            "vocab_size": len(tok),
            "hidden_size": 16,
            "intermediate_size": 16,
            "num_hidden_layers": 1,
            "num_attention_heads": 2,
            "max_position_embeddings": 32,
            "bos_token_id": 1,
            "eos_token_id": len(tok) - 1,
            "pad_token_id": len(tok) - 1,
        },
        vision_config={
            "hidden_size": 16,
            "intermediate_size": 16,
            "num_hidden_layers": 1,
            "num_attention_heads": 2,
            "image_size": 64,
            "patch_size": 16,
        },
        projection_dim=16,
    )
    t.Owlv2ForObjectDetection(config).eval().save_pretrained(folder)
    images = t.Owlv2ImageProcessor(size={"height": 64, "width": 64})
    t.Owlv2Processor(image_processor=images, tokenizer=tok).save_pretrained(folder)
    return folder


def save_blip2(folder: Path) -> Path:
    import torch

    t = tf()

    torch.manual_seed(0)
    tok = bert_tokenizer()
    processor = t.Blip2Processor(
        image_processor=t.BlipImageProcessor(size={"height": 32, "width": 32}), tokenizer=tok, num_query_tokens=4
    )
    config = t.Blip2Config(
        vision_config={
            "hidden_size": 16,
            "intermediate_size": 16,
            "num_hidden_layers": 1,
            "num_attention_heads": 2,
            "image_size": 32,
            "patch_size": 16,
        },
        qformer_config={
            "vocab_size": len(processor.tokenizer),
            "hidden_size": 16,
            "num_hidden_layers": 1,
            "num_attention_heads": 2,
            "intermediate_size": 16,
            "encoder_hidden_size": 16,
        },
        text_config={
            "model_type": "opt",
            "vocab_size": len(processor.tokenizer),
            "hidden_size": 16,
            "ffn_dim": 16,
            "num_hidden_layers": 1,
            "num_attention_heads": 2,
            "word_embed_proj_dim": 16,
            "max_position_embeddings": 64,
            "pad_token_id": 0,
            "bos_token_id": 2,
            "eos_token_id": 3,
        },
        num_query_tokens=4,
        image_token_index=processor.tokenizer.convert_tokens_to_ids("<image>"),
    )
    t.Blip2ForConditionalGeneration(config).eval().save_pretrained(folder)
    processor.save_pretrained(folder)
    return folder
